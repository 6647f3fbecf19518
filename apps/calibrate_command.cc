// `netcatch net calibrate MEASURED.yaml [CONFIG]`: fit the launch to a measured shot (issue 9 D5;
// the model, method and uncertainties are in net/calibrate.h), print the fit, the residuals and
// the uncertainties, and write the calibrated config (every key) and fit.json into --out.
// Exit 0: converged, identified and consistent; 3: written, but one of those is not (printed and
// in fit.json); 2: bad input, nothing written.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "cli_util.h"
#include "commands.h"
#include "netcatch/core/config.h"
#include "netcatch/net/calibrate.h"
#include "netcatch/net/warnings.h"

namespace netcatch::apps {
namespace fs = std::filesystem;

int RunNetCalibrate(const NetCalibrateArgs& a) {
  const char* cmd = "net calibrate";
  MeasuredShot meas;
  try {
    meas = LoadConfig<MeasuredShot>(a.measured, {});
  } catch (const ConfigError& e) {
    std::cerr << "netcatch net calibrate: measurement error in " << a.measured << ": " << e.what()
              << " (nothing written)\n";
    return 2;
  }
  const std::string path =
      a.config.empty() ? (fs::path(DataDir()) / "scenarios" / "net_default.yaml").string() : a.config;
  NetShotConfig cfg;
  try {
    cfg = LoadConfig<NetShotConfig>(path, a.overrides);
    CheckMeasurementAgainstNet(meas, cfg);
  } catch (const ConfigError& e) {
    const bool measured_key = e.key().rfind("measured.", 0) == 0 || e.key().rfind("fit.", 0) == 0;
    std::cerr << "netcatch net calibrate: " << (measured_key ? "measurement error in " + a.measured : "config error")
              << ": " << e.what() << " (nothing written)\n";
    return 2;
  }
  const std::string out =
      a.out.empty() ? (fs::path("out") / ("calibrate_" + fs::path(a.measured).stem().string())).string() : a.out;
  if (!CheckOutFolder(cmd, out)) return 2;
  PrintWarnings(cmd, NetConfigWarnings(cfg));  // of the starting config
  if (!a.quiet) {
    std::printf("netcatch net calibrate: %s against %s\n", a.measured.c_str(), path.c_str());
    std::printf("  free:");
    for (const auto& k : meas.fit.free) std::printf(" %s", k.c_str());
    std::printf("; %d measured figures; at most %d shots of %.3g s\n", meas.num_values(), meas.fit.max_shots,
                CalibrationDuration(meas));
  }
  ProgressBar bar("fitting", a.quiet);
  double best = INFINITY;
  CalibrationResult r;
  try {
    r = CalibrateLaunch(cfg, meas, [&](int shots, double chi2) {
      if (std::isfinite(chi2)) best = std::min(best, chi2);
      char detail[64];
      std::snprintf(detail, sizeof detail, "shot %d, best chi^2 %.4g", shots, best);
      bar.Update(std::min(1.0, double(shots) / meas.fit.max_shots), detail);
    });
  } catch (const ConfigError& e) {
    bar.Done();
    std::cerr << "netcatch net calibrate: config error: " << e.what() << " (nothing written)\n";
    return 2;
  }
  bar.Done();
  if (!a.quiet) {
    std::printf("  %s after %d iterations, %d shots (%.2f s of shots)\n", r.stop.c_str(), r.iterations, r.shots,
                r.seconds);
    std::printf("  chi^2 %.4g -> %.4g, %d degrees of freedom%s%s\n", r.chi2_start, r.chi2, r.dof,
                r.identified ? "" : "; NOT IDENTIFIED: the measurement does not determine the free parameters",
                r.consistent ? "" : "; INCONSISTENT: the model at its best does not reproduce the measurement "
                                    "within its sigmas (another net? free another parameter?)");
    std::printf("\n  %-26s %12s %12s %12s %12s  %s\n", "parameter", "start", "fitted", "+- sigma", "+- scaled",
                "unit");
    for (const auto& p : r.params)
      std::printf("  %-26s %12.6g %12.6g %12.3g %12.3g  %s%s\n", p.key.c_str(), p.start, p.value, p.sigma,
                  p.sigma_scaled, p.unit.c_str(), p.at_bound ? "  (at its bound)" : "");
    std::printf("  (sigma: (J^T J)^-1 with the stated sigmas and the model's jitter; scaled: times chi^2/dof)\n");
    if (r.params.size() > 1 && r.identified) {
      std::printf("  correlation:\n");
      for (std::size_t i = 0; i < r.params.size(); ++i) {
        std::printf("    %-26s", r.params[i].key.c_str());
        for (std::size_t j = 0; j < r.params.size(); ++j) std::printf(" %6.3f", r.correlation(i, j));
        std::printf("\n");
      }
    }
    std::printf("\n  %-26s %10s %9s %9s %10s %10s %9s  %s\n", "measured figure", "measured", "sigma", "jitter",
                "start", "fitted", "residual", "unit");
    for (const auto& x : r.residuals)
      std::printf("  %-26s %10.5g %9.3g %9.3g %10.5g %10.5g %+9.3f  %s\n", x.name.c_str(), x.measured, x.sigma,
                  x.jitter, x.start, x.fitted, x.normalised(), x.unit.c_str());
    std::printf("  (jitter: one shot's own scatter of the figure (8 shots 0.01 scales apart); model values are\n"
                "   4-shot means; residual = (fitted - measured) / sqrt(sigma^2 + 1.25 jitter^2))\n\n");
  }
  nlohmann::json j = r.ToJson();
  j["measured_file"] = a.measured;
  j["config_file"] = path;
  j["shot_duration_s"] = CalibrationDuration(meas);
  const std::string yaml = CalibratedConfigYaml(r, a.measured);
  if (!WriteStaged(cmd, out, [&](const std::string& dir) {
        std::ofstream(fs::path(dir) / "calibrated.yaml") << yaml;
        std::ofstream(fs::path(dir) / "fit.json") << j.dump(2) << "\n";
      }))
    return 2;
  if (!a.quiet) std::printf("  outputs: %s/{calibrated.yaml, fit.json}\n  run it: netcatch net %s/calibrated.yaml\n",
                            out.c_str(), out.c_str());
  return r.converged && r.identified && r.consistent ? 0 : 3;
}

}  // namespace netcatch::apps
