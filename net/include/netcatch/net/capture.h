// netcatch/net/capture.h — the capture verdict of a net shot at a target (DESIGN.md "Contact and
// capture"): captured / grazed / missed, and the time of first contact.
//
// The criterion is that the net wraps the target, judged at t_j = first contact + `judge_delay`
// (or at the end of the window if that comes first):
//   1. contact held: the net touches the target at every output time of [t_j - hold_time, t_j]
//      (a net that touched and bounced, slid or flew off is not holding it);
//   2. enclosure: seen along the approach axis a (the net's mean velocity relative to the
//      target at first contact), the target's centre lies inside the outline of the net — the
//      convex hull of all node positions projected on the plane normal to a — by at least
//      `enclosure_margin` at t_j. A net caught on the target by its edge, a corner thread or a
//      corner mass has the target at the rim of its outline (depth near zero or negative); a
//      centred hit leaves it well inside.
// captured = 1 and 2; grazed = some contact but not captured; missed = no contact at all.
// Why judge shortly after the impact rather than at an arbitrary end: the model has no
// entanglement (threads snagging on rotors, knots catching) — a net that wrapped a hovering
// target can recoil elastically off it a few tenths of a second later (its corner masses carry
// most of its momentum), which a real net fouling the rotors would not; measured on the default
// shot: wrapped from 0.39 s, recoiling from 0.58 s. judge_delay 0.15 s covers the wrap.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "netcatch/core/config.h"

namespace netcatch {

/// Verdict criterion parameters (schema struct, `capture.` keys).
struct CaptureParams {
  double judge_delay = 0.15;       // s, the verdict is taken this long after first contact
  double hold_time = 0.1;          // s, contact held over the hold_time before the verdict
  double enclosure_margin = 0.0;   // m, target centre this far inside the net's outline
  bool stop_at_verdict = true;     // end the simulation once the verdict is known: at the
                                   // judgement time after a contact, or once no contact is
                                   // possible before the window's end (a miss, shoot.h); false:
                                   // the whole `duration` window, to see what the net does afterwards

  template <class V>
  void Visit(V& v) {
    v("judge_delay", judge_delay, Field{"s", "verdict taken this long after first contact"}.Positive());
    v("hold_time", hold_time, Field{"s", "contact must be held over this time before the verdict"}.NonNegative());
    v("stop_at_verdict", stop_at_verdict,
      Field{"-", "end the shot once the verdict is known, also a proven miss (false: run the whole duration)"});
    v("enclosure_margin", enclosure_margin, Field{"m", "target centre inside the net outline by this"}.NonNegative());
  }
};

struct CaptureVerdict {
  enum class Outcome { kMissed, kGrazed, kCaptured };
  Outcome outcome = Outcome::kMissed;
  double first_contact_time = -1;  // s, -1 without contact
  double contact_time = 0;         // s, total time in contact (output sampling)
  bool contact_held = false;       // criterion 1
  double enclosure_depth = 0;      // m, criterion 2: signed depth of the centre in the outline
  Eigen::Vector3d approach_axis = Eigen::Vector3d::Zero();  // unit, world (zero without contact)
  int final_contacts = 0;          // contacting primitives at the end of the window
  double window_end = 0;           // s, time the verdict was taken (t_j)
  std::string note;                // e.g. "run ended early: ..." when the status is not complete
  bool captured() const { return outcome == Outcome::kCaptured; }
  nlohmann::json ToJson() const;
};

const char* OutcomeName(CaptureVerdict::Outcome o);

/// Signed distance (m) of the origin to the boundary of the convex hull of 2-D points: > 0 inside.
/// Fewer than 3 non-collinear points: the negated distance to the nearest point / segment.
double SignedDepthInHull2D(std::vector<Eigen::Vector2d> pts);

/// Inputs the verdict is taken from (all at the shot's output times).
struct CaptureEvidence {
  std::vector<double> t;          // s, output times of the window
  std::vector<int> num_contacts;  // contacting primitives at each output time
  double first_contact_time = -1; // s, exact to the integration step (-1: none)
  Eigen::Vector3d approach_axis = Eigen::Vector3d::Zero();  // unit, world (at first contact)
  const double* nodes = nullptr;  // [t.size()][num_nodes][3] node positions (world)
  int num_nodes = 0;
  const Eigen::Vector3d* target = nullptr;  // [t.size()] target centre (world)
};

CaptureVerdict EvaluateCapture(const CaptureEvidence& e, const CaptureParams& p);

}  // namespace netcatch
