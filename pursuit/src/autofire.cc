// Auto-fire geometry, the envelope build and the envelope scorer; see autofire.h.
#include "netcatch/pursuit/autofire.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <mutex>
#include <stdexcept>

#include "netcatch/net/net_shot.h"
#include "netcatch/pursuit/full_net_scorer.h"

namespace netcatch::pursuit {

namespace {
Vec3 V(const Vec3d& a) { return {a[0], a[1], a[2]}; }
Vec3 GunAxisBody(const GunParams& g) {
  const double a = g.pitch_deg * M_PI / 180;
  return {std::cos(a), 0, -std::sin(a)};
}
Mat3 FrameFromAxis(const Vec3& axis) {
  LaunchParams l;
  l.direction = {axis.x(), axis.y(), axis.z()};
  return ShooterFrame(l);
}
}  // namespace

ShooterFrameW ShooterAt(const VehicleSnapshot& b, const GunParams& gun) {
  ShooterFrameW s;
  s.muzzle_W = b.p_W + b.R_WB * V(gun.muzzle_offset);
  s.R_WS = FrameFromAxis(b.R_WB * GunAxisBody(gun));
  s.v_W = b.v_W;
  return s;
}

void ToShooter(const ShooterFrameW& s, const Vec3& p_W, const Vec3& v_W, Vec3& p_S, Vec3& v_S) {
  p_S = s.R_WS.transpose() * (p_W - s.muzzle_W);
  v_S = s.R_WS.transpose() * (v_W - s.v_W);
}

LaunchConditions TableConditions(const ShooterFrameW& s, const Mat3& R_WB) {
  // The gun's heading frame H: x_H = the launch axis on the horizontal, z_H up (the body frame of
  // a level pursuer). The table's level launch at velocity v_H has the same velocity relative to
  // its S as this shooter relative to its own (both S frames have y_S horizontal).
  const Vec3 axis = s.R_WS.col(0);
  Vec3 xh(axis.x(), axis.y(), 0);
  if (xh.norm() < 1e-9) xh = Vec3(R_WB(0, 0), R_WB(1, 0), 0);
  xh.normalize();
  const Vec3 yh = Vec3::UnitZ().cross(xh);
  return {xh.dot(s.v_W), yh.dot(s.v_W), s.v_W.z(), 0.0, std::asin(std::clamp(-axis.z(), -1.0, 1.0)) * 180 / M_PI};
}

bool Capturable(const Envelope& env, const std::string& test, const ShooterFrameW& s, const Mat3& R_WB,
                const Vec3& p_W, const Vec3& v_W) {
  if (!env.table) return Capturable(*env.model, test, s, p_W, v_W);
  const LaunchConditions c = TableConditions(s, R_WB);
  const Vec3 p = s.R_WS.transpose() * (p_W - s.muzzle_W);
  if (test == "static") return env.table->CapturableStatic(c, p);
  if (test == "rim")
    return (env.rim_margin >= 0 ? env.table->CaptureRim(c, p, s.R_WS.transpose() * v_W, env.rim_margin)
                                : env.table->CaptureRim(c, p, s.R_WS.transpose() * v_W)) >= 0;
  if (test == "sheet")
    return (env.rim_margin >= 0 ? env.table->CaptureSheet(c, p, s.R_WS.transpose() * v_W, env.rim_margin)
                                : env.table->CaptureSheet(c, p, s.R_WS.transpose() * v_W)) >= 0;
  return env.table->CaptureTimeOfFlight(c, p, s.R_WS.transpose() * v_W) >= 0;
}

bool Capturable(const EnvelopeModel& env, const std::string& test, const ShooterFrameW& s, const Vec3& p_W,
                const Vec3& v_W) {
  Vec3 p, v;
  ToShooter(s, p_W, v_W, p, v);
  if (test == "static") return env.CapturableStatic(p);
  return env.CaptureTimeOfFlight(p, v) >= 0;  // (rim and sheet need a table: refused at BuildEnvelope)
}

std::string ShotVerdict::Name(Kind k) {
  switch (k) {
    case Kind::kCaptured: return "captured";
    case Kind::kGrazed: return "grazed";
    case Kind::kMissed: return "missed";
  }
  return "?";
}

Envelope BuildEnvelope(const FireParams& fire, const GunParams& gun, const std::string& prefix) {
  namespace fs = std::filesystem;
  const auto t0 = std::chrono::steady_clock::now();
  if (fire.table != "none") {
    const std::string key = JoinKey(prefix, "table");
    fs::path tpath = fire.table;
    if (tpath.is_relative() && !fs::exists(tpath)) tpath = fs::path(DataDir()) / tpath;
    Envelope e;
    try {
      e.table = std::make_shared<const EnvelopeTable>(EnvelopeTable::Load(tpath.string()));
    } catch (const ConfigError& err) {
      throw ConfigError(key, "'" + fire.table + "'", err.expected());
    }
    if (std::abs(e.table->config().table.mount_pitch_deg - gun.pitch_deg) > 1e-9)
      throw ConfigError(key, "'" + fire.table + "'",
                        "a table built for gun.pitch_deg = " + FormatValue(gun.pitch_deg) + " (it was built for " +
                            FormatValue(e.table->config().table.mount_pitch_deg) + "); rebuild it or use table: none");
    if (fire.test == "rim" && !e.table->has_rim())
      throw ConfigError(JoinKey(prefix, "test"), "rim",
                        "a table with the net's rim (built with table.rim_angles > 0, e.g. envelope/loop.json); '" +
                            fire.table + "' has none");
    if (fire.test == "sheet" && !e.table->has_sheet())
      throw ConfigError(JoinKey(prefix, "test"), "sheet",
                        "a table with the net's sheet (built with table.rim_angles > 0 by this version, e.g. "
                        "envelope/loop.json); '" + fire.table + "' has none");
    EnvelopeParams ep;
    ep.open_fraction = e.table->config().table.open_fraction;
    LaunchConditions level;
    level.axis_pitch_deg = gun.pitch_deg;
    e.model = std::make_shared<const EnvelopeModel>(e.table->TrackAt(level), ep);
    e.build_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    e.net_scenario = tpath.string();
    e.rim_margin = fire.rim_margin;
    return e;
  }
  if (fire.test == "rim" || fire.test == "sheet")
    throw ConfigError(JoinKey(prefix, "test"), fire.test,
                      "a lookup table with the net's rim and sheet (fire.table), not table: none");
  fs::path path = fire.net_scenario;
  if (path.is_relative() && !fs::exists(path)) path = fs::path(DataDir()) / path;
  const std::string key = JoinKey(prefix, "net_scenario");
  if (!fs::exists(path)) throw ConfigError(key, "'" + fire.net_scenario + "'", "must be an existing net-shot YAML file");
  NetShotConfig cfg;
  try {
    cfg = LoadConfig<NetShotConfig>(path.string(), {});
  } catch (const ConfigError& e) {
    throw ConfigError(key, "'" + fire.net_scenario + "'", std::string("must be a valid net-shot config: ") + e.what());
  }
  // Launch along the gun axis of a level pursuer heading +x, from the origin, shooter at rest.
  const Vec3 axis = GunAxisBody(gun);
  cfg.launch.muzzle_position = {0, 0, 0};
  cfg.launch.direction = {axis.x(), axis.y(), axis.z()};
  cfg.launch.shooter_velocity = {0, 0, 0};
  cfg.output.nodes = false;
  const NetShotResult shot = SimulateNet(cfg);
  if (!shot.status.ok()) {
    // The net as configured cannot be flown (e.g. its solver gives up): an input problem of the
    // run, reported before anything is written (exit 2), not an internal error.
    char when[64];
    std::snprintf(when, sizeof when, " at t = %.4f s", shot.status.t_reached);
    throw ConfigError(key, "'" + fire.net_scenario + "'",
                      "a net shot that flies to its end (the envelope is built from its shot along the gun axis, "
                      "which ended with status " + shot.status.name() + when +
                      (shot.status.message.empty() ? "" : ": " + shot.status.message) + ")");
  }
  Envelope e;
  EnvelopeParams ep;
  ep.open_fraction = fire.open_fraction;
  e.model = std::make_shared<const EnvelopeModel>(CornerTrackFromShot(shot, cfg.launch), ep);
  e.build_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  e.net_scenario = path.string();
  return e;
}

ShotVerdict EnvelopeScorer::Score(const ShotRecord& shot) {
  ShotVerdict v;
  v.scorer = "envelope";
  if (shot.target.empty()) {
    v.detail = "no target state";
    return v;
  }
  Vec3 p, vel;
  ToShooter(shot.frame, shot.target.front().p, shot.target.front().v, p, vel);
  const double tof = env_->CaptureTimeOfFlight(p, vel);
  char buf[160];
  std::snprintf(buf, sizeof buf, "true target at fire time in S: [%.2f, %.2f, %.2f] m, rel. velocity [%.2f, %.2f, %.2f] m/s",
                p.x(), p.y(), p.z(), vel.x(), vel.y(), vel.z());
  v.detail = buf;
  if (tof >= 0) {
    v.kind = ShotVerdict::Kind::kCaptured;
    v.t_contact = shot.t_fire + tof;
  }
  return v;
}

namespace {
std::mutex& RegistryMutex() {
  static std::mutex m;
  return m;
}
std::map<std::string, ShotScorerFactory>& Registry() {
  static std::map<std::string, ShotScorerFactory> r;
  return r;
}
}  // namespace

void RegisterShotScorer(const std::string& kind, ShotScorerFactory f) {
  std::lock_guard<std::mutex> lock(RegistryMutex());
  Registry()[kind] = std::move(f);
}

std::unique_ptr<ShotScorer> MakeShotScorer(const ScorerParams& p, const Envelope& env, const std::string& prefix) {
  const double window = p.window > 0 ? p.window : env.model->t_close();
  if (p.kind == "envelope") return std::make_unique<EnvelopeScorer>(env.model, window);
  ShotScorerFactory f;
  {
    std::lock_guard<std::mutex> lock(RegistryMutex());
    auto it = Registry().find(p.kind);
    if (it != Registry().end()) f = it->second;
  }
  if (!f && p.kind == "full_net") return MakeFullNetScorer(env, p, prefix);
  if (!f)
    throw ConfigError(JoinKey(prefix, "kind"), "'" + p.kind + "'", "is not available in this build; use envelope or full_net");
  return f(env, p);
}

}  // namespace netcatch::pursuit
