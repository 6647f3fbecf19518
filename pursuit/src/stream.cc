// The paper_sim bearing stream and its scoring. See stream.h.
#include "netcatch/pursuit/stream.h"

#include <cmath>
#include <numbers>
#include <string>

#include "netcatch/core/rng.h"
#include "netcatch/pursuit/sensing.h"

namespace netcatch::pursuit {

namespace {
// Camera optical frame looking along the unit vector f (z_C = f, x_C right, y_C down).
Mat3 LookAt(const Vec3& f) {
  const Vec3 up = std::abs(f.z()) < 0.99 ? Vec3::UnitZ() : Vec3::UnitX();
  const Vec3 x = f.cross(up).normalized();  // right
  const Vec3 y = f.cross(x);                // down
  Mat3 R;
  R.col(0) = x;
  R.col(1) = y;
  R.col(2) = f;
  return R;
}
}  // namespace

std::vector<StreamStep> MakePaperSimStream(const PaperSimStreamParams& p, std::uint64_t seed) {
  SensingParams sp;
  sp.noise_sigma = p.bearing_sigma;
  sp.dropout_probability = p.dropout_probability;
  sp.latency = p.sensor_latency;
  std::vector<SyntheticBearingSensor> sensors(p.n_pursuers, SyntheticBearingSensor(sp));
  const RngStreams streams(seed);
  std::vector<std::mt19937_64> rngs;
  for (int i = 0; i < p.n_pursuers; ++i) rngs.push_back(streams.Stream("bearing" + std::to_string(i)));

  const int steps = static_cast<int>(std::floor(p.duration / p.dt + 1e-9)) + 1;
  std::vector<StreamStep> out(steps);
  for (int k = 0; k < steps; ++k) {
    StreamStep& s = out[k];
    s.t = k * p.dt;
    if (p.motion == "line") {
      s.target.p_W = Vec3(p.target_speed * s.t, 0.0, p.altitude);
      s.target.v_W = Vec3(p.target_speed, 0.0, 0.0);
    } else {
      const double w = p.target_speed / p.target_radius;  // rad/s
      const double a = w * s.t;
      s.target.p_W = Vec3(p.target_radius * std::cos(a), p.target_radius * std::sin(a), p.altitude);
      s.target.v_W = Vec3(-p.target_speed * std::sin(a), p.target_speed * std::cos(a), 0.0);
    }
    SensorContext ctx;
    ctx.t = s.t;
    ctx.target = s.target;
    ctx.pursuers.resize(p.n_pursuers);
    for (int i = 0; i < p.n_pursuers; ++i) {
      const double phi = 2.0 * std::numbers::pi * i / p.n_pursuers + p.formation_rate * s.t;
      ctx.pursuers[i].p_W = s.target.p_W + Vec3(p.formation_radius * std::cos(phi),
                                                p.formation_radius * std::sin(phi), p.formation_height);
    }
    for (int i = 0; i < p.n_pursuers; ++i) {
      ctx.self = i;
      ctx.p_WCam = ctx.pursuers[i].p_W;
      ctx.R_WC = LookAt((s.target.p_W - ctx.p_WCam).normalized());
      s.bearings.push_back(sensors[i].Measure(ctx, rngs[i]));
    }
  }
  return out;
}

StreamErrors RunOnStream(EstimationNetwork& net, const std::vector<StreamStep>& stream, double t_from,
                         std::mt19937_64& rng) {
  StreamErrors e;
  double sp = 0, sv = 0, sm = 0;
  for (std::size_t k = 0; k < stream.size(); ++k) {
    const StreamStep& s = stream[k];
    const double dt = k == 0 ? (stream.size() > 1 ? stream[1].t - stream[0].t : 0.0) : s.t - stream[k - 1].t;
    net.Step(s.t, dt, s.bearings, rng);
    if (s.t < t_from - 1e-9) continue;
    for (std::size_t i = 0; i < s.bearings.size(); ++i) {
      if (!net.Initialised(static_cast<int>(i))) {
        e.all_initialised = false;
        continue;
      }
      const Vec6 x = net.Estimate(static_cast<int>(i));
      if (!x.allFinite()) {
        e.finite = false;
        continue;
      }
      const double ep = (x.head<3>() - s.target.p_W).norm();
      const double ev = (x.tail<3>() - s.target.v_W).norm();
      sp += ep * ep;
      sm += ep;
      sv += ev * ev;
      e.position_max = std::max(e.position_max, ep);
      ++e.samples;
    }
  }
  if (e.samples > 0) {
    e.position_rmse = std::sqrt(sp / e.samples);
    e.position_mean = sm / e.samples;
    e.velocity_rmse = std::sqrt(sv / e.samples);
  }
  return e;
}

}  // namespace netcatch::pursuit
