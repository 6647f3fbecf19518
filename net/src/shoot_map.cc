// Capture maps (shoot_map.h).
#include "netcatch/net/shoot_map.h"

#include <algorithm>
#include <atomic>
#include <charconv>
#include <chrono>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <random>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "netcatch/core/output.h"
#include "netcatch/core/rng.h"
#include "netcatch/net/envelope.h"

namespace netcatch {

std::vector<double> GridAxis::Values() const {
  std::vector<double> v;
  for (int i = 0; i < n; ++i) v.push_back(n == 1 ? lo : lo + (hi - lo) * i / (n - 1));
  return v;
}

GridAxis ParseGridAxis(const std::string& flag, const std::string& text, bool positive) {
  const std::string expected =
      std::string("expected LO:HI:N (N >= 1 evenly spaced values, LO <= HI, N = 1 only with LO = HI) or one number") +
      (positive ? ", every value > 0 (m)" : " (m)");
  auto number = [&](const std::string& s, double& out) {
    std::size_t used = 0;
    try {
      out = std::stod(s, &used);
    } catch (const std::exception&) {
      return false;
    }
    return used == s.size() && std::isfinite(out);
  };
  GridAxis g;
  std::vector<std::string> parts;
  std::stringstream ss(text);
  for (std::string part; std::getline(ss, part, ':');) parts.push_back(part);
  if (!text.empty() && text.back() == ':') parts.push_back("");
  const std::string shown = "'" + text + "'";
  if (parts.size() == 1) {
    if (!number(parts[0], g.lo)) throw ConfigError(flag, shown, expected);
    g.hi = g.lo;
    g.n = 1;
  } else if (parts.size() == 3) {
    double n = 0;
    if (!number(parts[0], g.lo) || !number(parts[1], g.hi) || !number(parts[2], n))
      throw ConfigError(flag, shown, expected);
    if (n != std::floor(n) || n < 1 || n > 10000)
      throw ConfigError(flag, shown, "expected a whole number of points N in 1..10000 after the second ':'");
    g.n = static_cast<int>(n);
    if (g.hi < g.lo) throw ConfigError(flag, shown, "is reversed: expected LO <= HI");
    if (g.n == 1 && g.hi != g.lo) throw ConfigError(flag, shown, "expected N >= 2 points for LO < HI (N = 1 is the single value LO = HI)");
    if (g.n > 1 && g.hi == g.lo) throw ConfigError(flag, shown, "expected LO < HI for N >= 2 points (not the same value N times)");
  } else {
    throw ConfigError(flag, shown, expected);
  }
  if (positive && g.lo <= 0) throw ConfigError(flag, shown, "expected every value > 0 (m)");
  return g;
}

namespace {

// The seeded perturbation of twin k of a grid point (shoot_map.h).
struct Twin {
  Eigen::Vector2d disc = Eigen::Vector2d::Zero();  // m, (y_S, z_S) displacement
  double speed_factor = 1;
};

Twin DrawTwin(std::uint64_t seed, double range, double offset, double height, int k, double jitter) {
  char name[160];
  std::snprintf(name, sizeof name, "shoot_map/%.17g/%.17g/%.17g/%d", range, offset, height, k);
  std::mt19937_64 g = RngStreams(seed).Stream(name);
  std::uniform_real_distribution<double> u(0, 1);
  std::normal_distribution<double> n(0, 1);
  Twin t;
  const double r = jitter * std::sqrt(u(g)), a = 2 * M_PI * u(g);
  t.disc = {r * std::cos(a), r * std::sin(a)};
  t.speed_factor = 1 + 1e-6 * n(g);
  return t;
}

}  // namespace

MapResult ShootMap(const ShootConfig& cfg, const TriangleMesh& mesh, const MapParams& p, const ProgressFn& progress) {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  MapResult res;
  if (p.perturb < 0) throw ConfigError(p.flag_prefix + "perturb", std::to_string(p.perturb), "expected a number of twins >= 0");
  if (p.jobs < 1) throw ConfigError(p.flag_prefix + "jobs", std::to_string(p.jobs), "expected a number of threads >= 1");
  if (!(p.jitter >= 0) || !std::isfinite(p.jitter)) throw ConfigError(p.flag_prefix + "jitter", FormatValue(p.jitter), "expected >= 0 (m)");
  for (double R : p.range.Values())
    if (!(R > 0)) throw ConfigError(p.flag_prefix + "range", FormatValue(R), "expected ranges > 0 (m along the gun axis)");

  // The aim points: the net centre's free flight (the same net, launch and integrator, no target).
  const std::clock_t cpu0 = std::clock();
  const NetShotResult free = SimulateNet(static_cast<const NetShotConfig&>(cfg));
  res.free_flight_seconds = free.wall_seconds;
  res.free_flight_cpu_seconds = static_cast<double>(std::clock() - cpu0) / CLOCKS_PER_SEC;
  res.path = NetCentrePath(free, cfg.launch);
  res.reach = res.path.reach;
  for (double R : p.range.Values()) {
    const CentreAtRange aim = CentrePathAt(res.path, cfg.launch, R);
    if (!aim.reached) {
      char why[200];
      std::snprintf(why, sizeof why, "is beyond the net's reach: expected ranges its centre reaches, %.3f to %.3f m within duration = %g s",
                    res.path.range.empty() ? 0.0 : res.path.range.front(), res.reach, cfg.duration);
      throw ConfigError(p.flag_prefix + "range", FormatValue(R) + " m", why);
    }
    MapRange mr;
    mr.range = R;
    mr.aim = aim;
    res.ranges.push_back(mr);
  }

  const Eigen::Matrix3d R_WS = ShooterFrame(cfg.launch);
  const Eigen::Vector3d v(cfg.target.velocity[0], cfg.target.velocity[1], cfg.target.velocity[2]);
  const Eigen::Vector3d acc(cfg.target.acceleration[0], cfg.target.acceleration[1], cfg.target.acceleration[2]);
  for (const MapRange& mr : res.ranges)
    for (double y : p.offset.Values())
      for (double z : p.height.Values()) {
        MapCell c;
        c.range = mr.range;
        c.offset = y;
        c.height = z;
        c.t_arrival = mr.aim.t;
        c.p_W = mr.aim.p_W + R_WS.col(1) * y + R_WS.col(2) * z;
        c.p0_W = TargetStartFor(c.p_W, c.t_arrival, v, acc);
        c.twins = p.perturb;
        res.cells.push_back(c);
      }

  // Every (point, twin) is one job; results land in their own slots (no order dependence).
  const int K = p.perturb;
  const std::size_t n_jobs = res.cells.size() * static_cast<std::size_t>(K + 1);
  std::vector<char> twin_captured(n_jobs, 0);
  std::vector<double> job_seconds(n_jobs, 0);
  std::atomic<std::size_t> next{0}, done{0};
  std::atomic<bool> stop{false};
  std::mutex error_mutex, progress_mutex;
  std::string error;
  auto worker = [&] {
    for (std::size_t j = next++; j < n_jobs && !stop; j = next++) {
      const std::size_t ci = j / (K + 1);
      const int k = static_cast<int>(j % (K + 1));  // 0: the point's own shot
      MapCell& c = res.cells[ci];
      ShootConfig s = cfg;
      s.capture.stop_at_verdict = true;
      Eigen::Vector3d p_W = c.p_W;
      if (k > 0) {
        const Twin tw = DrawTwin(cfg.seed, c.range, c.offset, c.height, k, p.jitter);
        p_W += R_WS.col(1) * tw.disc.x() + R_WS.col(2) * tw.disc.y();
        s.launch.speed *= tw.speed_factor;
        s.launch.corner_speed *= tw.speed_factor;
      }
      const Eigen::Vector3d p0 = TargetStartFor(p_W, c.t_arrival, v, acc);
      s.target.position = {p0.x(), p0.y(), p0.z()};
      try {
        const ShotResult r = SimulateShot(s, mesh);
        job_seconds[j] = r.net.wall_seconds;
        if (k == 0) {
          c.verdict = r.verdict;
          c.status = r.net.status.name();
          c.max_penetration = r.max_penetration;
          c.pierced_queries = r.pierced_queries;
        }
        twin_captured[j] = r.verdict.captured();
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (error.empty()) error = e.what();
        stop = true;
      }
      const std::size_t d = ++done;
      if (progress) {
        std::lock_guard<std::mutex> lock(progress_mutex);
        if (!progress(static_cast<double>(d) / n_jobs)) stop = true;
      }
    }
  };
  const int jobs = std::max(1, std::min<int>(p.jobs, static_cast<int>(std::max<std::size_t>(1, n_jobs))));
  std::vector<std::thread> threads;
  for (int i = 1; i < jobs; ++i) threads.emplace_back(worker);
  worker();
  for (auto& t : threads) t.join();
  if (!error.empty()) throw std::runtime_error("shoot map: a shot failed: " + error);
  if (stop) throw std::runtime_error("shoot map: stopped by the caller");
  res.shots = static_cast<long>(n_jobs);

  for (std::size_t ci = 0; ci < res.cells.size(); ++ci) {
    MapCell& c = res.cells[ci];
    int caught = 0;
    for (int k = 1; k <= K; ++k) caught += twin_captured[ci * (K + 1) + k];
    c.twins_captured = caught;
    c.capture_probability = (caught + (c.verdict.captured() ? 1 : 0)) / static_cast<double>(K + 1);
  }
  for (double s : job_seconds) res.shot_cpu_seconds += s;

  // Per range: counts and the captured radius.
  for (MapRange& mr : res.ranges) {
    for (const MapCell& c : res.cells) {
      if (c.range != mr.range) continue;
      ++mr.cells;
      mr.captured += c.verdict.outcome == CaptureVerdict::Outcome::kCaptured;
      mr.grazed += c.verdict.outcome == CaptureVerdict::Outcome::kGrazed;
      mr.missed += c.verdict.outcome == CaptureVerdict::Outcome::kMissed;
      mr.flips += c.flips();
      const double d = std::hypot(c.offset, c.height);
      if (c.counts_captured())
        mr.farthest_captured = std::max(mr.farthest_captured, d);
      else if (mr.nearest_uncaptured < 0 || d < mr.nearest_uncaptured)
        mr.nearest_uncaptured = d;
    }
    // The largest distance of a captured point nearer than every point that is not (points at the
    // same distance, to rounding, as an uncaught one do not count: hypot(0.6, 0.4) vs hypot(0.4, 0.6)).
    mr.captured_radius = 0;
    for (const MapCell& c : res.cells) {
      const double d = std::hypot(c.offset, c.height);
      if (c.range == mr.range && c.counts_captured() &&
          (mr.nearest_uncaptured < 0 || d < mr.nearest_uncaptured - 1e-9))
        mr.captured_radius = std::max(mr.captured_radius, d);
    }
    mr.radius_is_lower_bound = mr.nearest_uncaptured < 0 && mr.captured > 0;
    bool nearest_captured = false;
    double nearest = 1e300;
    for (const MapCell& c : res.cells) {
      const double d = std::hypot(c.offset, c.height);
      if (c.range == mr.range && d < nearest) {
        nearest = d;
        nearest_captured = c.counts_captured();
      }
    }
    mr.any_within = nearest_captured;
  }
  res.wall_seconds = std::chrono::duration<double>(Clock::now() - start).count();
  res.cpu_seconds = static_cast<double>(std::clock() - cpu0) / CLOCKS_PER_SEC;
  return res;
}

const std::vector<std::string>& MapColumns() {
  static const std::vector<std::string> c = {
      "range_m", "offset_m", "height_m", "x_m", "y_m", "z_m", "x0_m", "y0_m", "z0_m", "t_arrival_s",
      "outcome", "first_contact_s", "contact_held", "enclosure_depth_m", "contact_time_s", "twins",
      "twins_captured", "capture_probability", "flips", "status", "max_penetration_m", "pierced_queries"};
  return c;
}

const std::vector<std::string>& MapRangeColumns() {
  static const std::vector<std::string> c = {
      "range_m", "t_arrival_s", "aim_x_m", "aim_y_m", "aim_z_m", "aim_lateral_m", "aim_drop_m", "points",
      "captured", "grazed", "missed", "flips", "captured_radius_m", "radius_is_lower_bound", "nearest_uncaptured_m",
      "farthest_captured_m"};
  return c;
}

namespace {

// Shortest text that reads back to the same double.
std::string Num(double v) {
  char b[32];
  const auto r = std::to_chars(b, b + sizeof b, v);
  return std::string(b, r.ptr);
}

// A text CSV (words and numbers); throws when the write fails (disk full).
void WriteRows(const std::string& path, const std::vector<std::string>& header,
               const std::vector<std::vector<std::string>>& rows) {
  std::ofstream f(path);
  auto line = [&](const std::vector<std::string>& r) {
    for (std::size_t i = 0; i < r.size(); ++i) f << (i ? "," : "") << r[i];
    f << "\n";
  };
  line(header);
  for (const auto& r : rows) line(r);
  f.close();
  if (!f) throw std::runtime_error("cannot write " + path);
}

}  // namespace

void WriteShootMap(const std::string& dir, const ShootConfig& cfg, const std::string& resolved_yaml,
                   const MapParams& p, const MapResult& r) {
  namespace fs = std::filesystem;
  fs::create_directories(dir);
  WriteText((fs::path(dir) / "config.resolved.yaml").string(), resolved_yaml);
  std::vector<std::vector<std::string>> rows;
  for (const MapCell& c : r.cells) {
    const CaptureVerdict& v = c.verdict;
    rows.push_back({Num(c.range), Num(c.offset), Num(c.height), Num(c.p_W.x()), Num(c.p_W.y()), Num(c.p_W.z()),
                    Num(c.p0_W.x()), Num(c.p0_W.y()), Num(c.p0_W.z()), Num(c.t_arrival), OutcomeName(v.outcome),
                    v.first_contact_time >= 0 ? Num(v.first_contact_time) : "", v.contact_held ? "yes" : "no",
                    v.first_contact_time >= 0 ? Num(v.enclosure_depth) : "", Num(v.contact_time),
                    std::to_string(c.twins), std::to_string(c.twins_captured), Num(c.capture_probability),
                    c.flips() ? "yes" : "no", c.status, Num(c.max_penetration), std::to_string(c.pierced_queries)});
  }
  WriteRows((fs::path(dir) / "map.csv").string(), MapColumns(), rows);
  rows.clear();
  nlohmann::json jr = nlohmann::json::array();
  for (const MapRange& m : r.ranges) {
    rows.push_back({Num(m.range), Num(m.aim.t), Num(m.aim.p_W.x()), Num(m.aim.p_W.y()), Num(m.aim.p_W.z()),
                    Num(m.aim.lateral()), Num(m.aim.drop()), std::to_string(m.cells), std::to_string(m.captured),
                    std::to_string(m.grazed), std::to_string(m.missed), std::to_string(m.flips),
                    Num(m.captured_radius), m.radius_is_lower_bound ? "yes" : "no",
                    m.nearest_uncaptured >= 0 ? Num(m.nearest_uncaptured) : "",
                    m.farthest_captured >= 0 ? Num(m.farthest_captured) : ""});
    jr.push_back({{"range_m", m.range},
                  {"t_arrival_s", m.aim.t},
                  {"aim_W_m", {m.aim.p_W.x(), m.aim.p_W.y(), m.aim.p_W.z()}},
                  {"aim_lateral_m", m.aim.lateral()},
                  {"aim_drop_m", m.aim.drop()},
                  {"points", m.cells},
                  {"captured", m.captured},
                  {"grazed", m.grazed},
                  {"missed", m.missed},
                  {"flips", m.flips},
                  {"captured_radius_m", m.captured_radius},
                  {"radius_is_lower_bound", m.radius_is_lower_bound},
                  {"nearest_uncaptured_m", m.nearest_uncaptured},
                  {"farthest_captured_m", m.farthest_captured}});
  }
  WriteRows((fs::path(dir) / "ranges.csv").string(), MapRangeColumns(), rows);
  auto axis = [](const GridAxis& g) { return nlohmann::json{{"lo", g.lo}, {"hi", g.hi}, {"n", g.n}}; };
  const Eigen::Matrix3d R_WS = ShooterFrame(cfg.launch);
  nlohmann::json j;
  j["grid"] = {{"range_m", axis(p.range)}, {"offset_m", axis(p.offset)}, {"height_m", axis(p.height)},
               {"perturb", p.perturb}, {"jitter_m", p.jitter}};
  j["frame"] = {{"axis", {R_WS(0, 0), R_WS(1, 0), R_WS(2, 0)}},
                {"offset_direction", {R_WS(0, 1), R_WS(1, 1), R_WS(2, 1)}},
                {"height_direction", {R_WS(0, 2), R_WS(1, 2), R_WS(2, 2)}}};
  j["reach_m"] = r.reach;
  j["ranges"] = jr;
  j["shots"] = r.shots;
  j["seed"] = cfg.seed;
  WriteJson((fs::path(dir) / "map.json").string(), j);
  // Wall-clock figures apart, so that map.json and the tables repeat byte for byte.
  WriteJson((fs::path(dir) / "timing.json").string(), {{"wall_seconds", r.wall_seconds},
                                                       {"free_flight_seconds", r.free_flight_seconds},
                                                       {"cpu_seconds", r.cpu_seconds},
                                                       {"free_flight_cpu_seconds", r.free_flight_cpu_seconds},
                                                       {"shot_seconds_summed", r.shot_cpu_seconds},
                                                       {"shots", r.shots},
                                                       {"jobs", p.jobs}});
}

}  // namespace netcatch
