// scorer: full_net — the full net + contact shot on the true target at fire time; see
// full_net_scorer.h.
#include "netcatch/pursuit/full_net_scorer.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <mutex>

namespace netcatch::pursuit {

namespace {

Vec3d D(const Vec3& a) { return {a.x(), a.y(), a.z()}; }

ShotVerdict::Kind Map(CaptureVerdict::Outcome o) {
  switch (o) {
    case CaptureVerdict::Outcome::kCaptured: return ShotVerdict::Kind::kCaptured;
    case CaptureVerdict::Outcome::kGrazed: return ShotVerdict::Kind::kGrazed;
    case CaptureVerdict::Outcome::kMissed: return ShotVerdict::Kind::kMissed;
  }
  return ShotVerdict::Kind::kMissed;
}

// A ConfigError of the assembled shot, renamed to the pursuit key the value came from: contact /
// capture keys are scorer.*, and so are the shot's output rate (scorer.rate_hz) and its duration
// when scorer.window sets it (FullNetShotConfig); everything else comes from the net scenario
// (fire.net_scenario).
[[noreturn]] void Rethrow(const ConfigError& e, const std::string& prefix, const ScorerParams& p,
                          const std::string& net_scenario) {
  const std::string& k = e.key();
  if (k.rfind("contact.", 0) == 0 || k.rfind("capture.", 0) == 0) throw ConfigError(JoinKey(prefix, k), e.value(), e.expected());
  if (k.rfind("target.mesh", 0) == 0) throw ConfigError(JoinKey(prefix, "mesh"), e.value(), e.expected());
  if (k == "output.rate_hz") throw ConfigError(JoinKey(prefix, "rate_hz"), e.value(), e.expected());
  if (k == "duration" && p.window > 0) throw ConfigError(JoinKey(prefix, "window"), e.value(), e.expected());
  throw ConfigError("fire.net_scenario", "'" + net_scenario + "'",
                    "a net shot the full-net scorer can run (" + std::string(e.what()) + ")");
}

}  // namespace

ShootConfig FullNetShotConfig(const NetShotConfig& base, const ScorerParams& p, const ShotRecord& shot) {
  ShootConfig c;
  static_cast<NetShotConfig&>(c) = base;
  // Launch from the shooter at fire time, along the gun axis x_S (autofire.h ShooterAt).
  c.launch.muzzle_position = D(shot.frame.muzzle_W);
  c.launch.direction = D(Vec3(shot.frame.R_WS.col(0)));
  c.launch.shooter_velocity = D(shot.frame.v_W);
  c.net.wind = D(shot.wind_W);
  if (p.window > 0) c.duration = p.window;
  c.output.rate_hz = p.rate_hz;
  c.output.nodes = false;
  c.contact = p.contact;
  c.capture = p.capture;
  // The target: its true state at fire time, held on a constant-acceleration path (later
  // manoeuvres are ignored; Score() measures how far the true path strays from it).
  c.target.mesh = p.mesh;
  c.target.motion = p.target_motion;
  if (!shot.target.empty()) {
    const TargetState& ts = shot.target.front();
    c.target.position = D(ts.p);
    c.target.velocity = D(ts.v);
    c.target.acceleration = D(ts.a);
    const double vxy2 = ts.v.head<2>().squaredNorm();
    c.target.yaw = vxy2 > 1e-12 ? std::atan2(ts.v.y(), ts.v.x()) : 0.0;
    // Heading follows the velocity: yaw rate (v x a)_z / |v_xy|^2 (0 when hovering).
    const double yaw_rate = vxy2 > 1e-2 ? (ts.v.x() * ts.a.y() - ts.v.y() * ts.a.x()) / vxy2 : 0.0;
    c.target.angular_velocity = {0.0, 0.0, yaw_rate};
  }
  return c;
}

FullNetScorer::FullNetScorer(NetShotConfig base, ScorerParams params, std::shared_ptr<const TriangleMesh> mesh)
    : base_(std::move(base)), params_(std::move(params)), mesh_(std::move(mesh)) {
  window_ = params_.window > 0 ? params_.window : base_.duration;
}

ShotVerdict FullNetScorer::Score(const ShotRecord& shot) {
  ShotVerdict v;
  v.scorer = "full_net";
  if (shot.target.empty()) {
    v.detail = "no target state";
    return v;
  }
  const ShootConfig cfg = FullNetShotConfig(base_, params_, shot);
  last_ = SimulateShot(cfg, *mesh_);
  const CaptureVerdict& cv = last_.verdict;
  v.kind = Map(cv.outcome);
  v.t_contact = cv.first_contact_time >= 0 ? shot.t_fire + cv.first_contact_time : -1;
  v.max_penetration = last_.max_penetration;
  v.pierced_queries = last_.pierced_queries;

  // How far the true target strayed from the constant-acceleration path the shot assumed, up to the
  // verdict (recorded at the physics rate from the fire time on).
  const TargetState& s0 = shot.target.front();
  double dev = 0;
  for (std::size_t k = 0; k < shot.target.size() && k < shot.t.size(); ++k) {
    const double tau = shot.t[k] - shot.t_fire;
    if (tau > cv.window_end + 1e-9) break;
    const Vec3 model = s0.p + s0.v * tau + 0.5 * tau * tau * s0.a;
    dev = std::max(dev, (shot.target[k].p - model).norm());
  }
  Vec3 p_S, v_S;
  ToShooter(shot.frame, s0.p, s0.v, p_S, v_S);
  char buf[320];
  if (cv.first_contact_time >= 0)
    std::snprintf(buf, sizeof buf,
                  "target in S [%.2f, %.2f, %.2f] m; first contact +%.3f s, held %s, enclosure depth %.3f m; "
                  "path dev %.3f m",
                  p_S.x(), p_S.y(), p_S.z(), cv.first_contact_time, cv.contact_held ? "yes" : "no",
                  cv.enclosure_depth, dev);
  else
    std::snprintf(buf, sizeof buf, "target in S [%.2f, %.2f, %.2f] m; no contact in %.2f s; path dev %.3f m",
                  p_S.x(), p_S.y(), p_S.z(), cv.window_end, dev);
  v.detail = buf;
  v.status = last_.net.status;
  if (!last_.net.status.ok()) v.detail += "; shot status " + last_.net.status.name() + ": " + last_.net.status.message;
  if (!cv.note.empty()) v.detail += "; " + cv.note;
  if (last_.pierced_queries > 0)
    v.detail += "; a thread reached the target's surface in " + std::to_string(last_.pierced_queries) +
                " contact queries (the net can pass through it: raise contact.frequency)";
  return v;
}

std::shared_ptr<const TriangleMesh> SharedTargetMesh(const std::string& mesh, const std::string& key) {
  // One mesh per name for the whole process: a batch (and a Python session) loads it once.
  static std::mutex mu;
  static std::map<std::string, std::shared_ptr<const TriangleMesh>> cache;
  std::lock_guard<std::mutex> lock(mu);
  auto it = cache.find(mesh);
  if (it != cache.end()) return it->second;
  std::shared_ptr<const TriangleMesh> m;
  try {
    m = std::make_shared<const TriangleMesh>(LoadTargetMesh(mesh));
  } catch (const ConfigError& e) {
    throw ConfigError(key, e.value(), e.expected());
  }
  cache.emplace(mesh, m);
  return m;
}

std::unique_ptr<ShotScorer> MakeFullNetScorer(const Envelope& env, const ScorerParams& p, const std::string& prefix) {
  if (env.net_scenario.empty())
    throw ConfigError("fire.net_scenario", "''", "the net-shot YAML of the envelope (the full-net scorer shoots that net)");
  NetShotConfig base;
  if (env.table) {
    // The net the envelope table was built from (its hash guards it): the scorer shoots that net.
    base = env.table->config();
  } else {
    try {
      base = LoadConfig<NetShotConfig>(env.net_scenario, {});
    } catch (const ConfigError& e) {
      throw ConfigError("fire.net_scenario", "'" + env.net_scenario + "'", std::string("a valid net-shot config: ") + e.what());
    }
  }
  auto mesh = SharedTargetMesh(p.mesh, JoinKey(prefix, "mesh"));
  // Check once that the assembled shot is runnable (e.g. Bullet cannot take a target).
  ShotRecord probe;
  probe.target.emplace_back();
  try {
    FullNetShotConfig(base, p, probe).Validate();
  } catch (const ConfigError& e) {
    Rethrow(e, prefix, p, env.net_scenario);
  }
  return std::make_unique<FullNetScorer>(std::move(base), p, std::move(mesh));
}

}  // namespace netcatch::pursuit
