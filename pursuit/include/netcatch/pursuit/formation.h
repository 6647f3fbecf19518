// netcatch/pursuit/formation.h — the uniform circular formation around the estimated target
// (paper section VI-A, Fig. 4) and the minimum-separation safety term.
//
// Slot i of N: dp_i = [rho cos(phi_i), rho sin(phi_i), h], phi_i = phase + 2 pi i / N + spin t.
// The height offset h puts the target on the net gun's axis: the gun is fixed forward, pitched
// `gun_pitch` below the body x axis, and the pursuer yaws towards the target, so
// h = rho tan(gun_pitch) - (gun height below the body origin, neglected) — "auto" — or a number.
// Yaw: towards the estimated target.
// Safety: for every other pursuer j closer than `safety_distance`, a repulsive acceleration
//   a_i += k (d_s - d) / (d_s - d_min) n_ji  -  c (relative velocity along n_ji, if closing) n_ji
// plus a braking term for fast approaches, c^2 / (2 (d - d_min - margin)) / 2 along n_ji for a
// pair closing at speed c (each pursuer takes half of the needed relative deceleration),
// is added to the MPC output; the repulsion grows without bound as d -> d_min. Before it is added, the part
// of the MPC's acceleration that points towards such a neighbour is removed (faded in with the
// same x = (d_s - d)/(d_s - d_min), in full from x = 1/2), so the tracking term can never push
// two pursuers together against the safety term (Guard()).
#pragma once

#include <vector>

#include "netcatch/core/config.h"
#include "netcatch/pursuit/interfaces.h"

namespace netcatch::pursuit {

struct FormationParams {
  double radius = 4.0;              // m, horizontal distance rho of each slot from the target
  AutoDouble height_offset;         // m, slot height above the target; auto = radius tan(gun pitch)
  double phase_deg = 0.0;           // deg, angle of slot 0 (from +x, counter-clockwise)
  double spin_rate_deg = 0.0;       // deg/s, rotation of the whole formation
  double track_radius_factor = 1.5; // -, mode `track`: the ring is this times wider
  bool safety = true;               // the separation safety term (off only for studies and tests)
  double min_separation = 2.0;      // m, pursuers must never be closer (centre to centre)
  double safety_distance = 4.0;     // m, the safety term acts below this separation
  double safety_gain = 6.0;         // m/s^2, repulsion at the safety distance scale
  double safety_damping = 2.0;      // 1/s, damping of closing relative velocity inside the safety distance
  double min_altitude = 2.0;        // m, slots are never placed below this height (world z)
  double braking_accel = 5.0;       // m/s^2, deceleration a pursuer can spare for collision braking
  double braking_margin = 0.5;      // m, braking aims to stop this far outside min_separation

  template <class V>
  void Visit(V& v) {
    v("radius", radius, Field{"m", "horizontal slot distance from the target"}.Positive());
    v("height_offset", height_offset, Field{"m", "slot height above the target, or auto (gun on target)"});
    v("phase_deg", phase_deg, Field{"deg", "angle of slot 0"});
    v("spin_rate_deg", spin_rate_deg, Field{"deg/s", "rotation rate of the formation"});
    v("track_radius_factor", track_radius_factor, Field{"-", "ring widening in mode track"}.AtLeast(1));
    v("safety", safety, Field{"-", "separation safety term on"});
    v("min_separation", min_separation, Field{"m", "minimum pursuer separation"}.Positive());
    v("safety_distance", safety_distance, Field{"m", "separation below which the safety term acts"}.Positive());
    v("safety_gain", safety_gain, Field{"m/s^2", "repulsion gain"}.NonNegative());
    v("safety_damping", safety_damping, Field{"1/s", "closing-velocity damping"}.NonNegative());
    v("min_altitude", min_altitude, Field{"m", "lowest slot height"});
    v("braking_accel", braking_accel, Field{"m/s^2", "deceleration budget for collision braking"}.Positive());
    v("braking_margin", braking_margin, Field{"m", "braking stops this far outside min_separation"}.NonNegative());
  }
  void Check(const std::string& prefix) const;
};

class Formation {
 public:
  Formation(const FormationParams& p, int num_pursuers, double gun_pitch_rad);
  /// Offset dp_i of slot i at time t (m, world) at radius factor `widen` (1 = surround).
  Vec3 Offset(int i, double t, double widen = 1.0) const;
  double height_offset() const { return h_; }
  /// Yaw (rad) pointing from p_W to the target position p_T (horizontal).
  static double YawTowards(const Vec3& p_W, const Vec3& p_T);
  /// Safety acceleration of pursuer i (m/s^2, world) from the others' positions/velocities.
  Vec3 Safety(int i, const std::vector<Vec3>& p, const std::vector<Vec3>& v) const;
  /// The MPC acceleration u of pursuer i with its components towards close neighbours removed.
  Vec3 Guard(int i, const Vec3& u, const std::vector<Vec3>& p, const std::vector<Vec3>& v) const;
  /// Relative deceleration (m/s^2) a pair at distance d closing at `closing` m/s needs to stop
  /// braking_margin outside min_separation.
  double BrakingNeed(double d, double closing) const;
  const FormationParams& params() const { return p_; }

 private:
  FormationParams p_;
  int n_;
  double h_;
};

}  // namespace netcatch::pursuit
