// apps/commands.h — the `netcatch` subcommands. main.cc parses the command line (CLI11 lives
// there only) and calls these. Exit codes: 0 complete, 2 bad input (nothing written),
// 3 the run ended with a non-complete status (outputs written, status in stats.json), 1 internal error.
#pragma once

#include <string>
#include <vector>

namespace netcatch::apps {

struct NetCommandArgs {
  std::string config;                  // empty = data/scenarios/net_default.yaml
  std::vector<std::string> overrides;  // key.path=value
  std::string out;                     // empty = out/<scenario name>
  bool quiet = false;
};
int RunNetCommand(const NetCommandArgs& a);

// `netcatch net calibrate MEASURED.yaml [CONFIG]` (calibrate_command.cc): exit 0 fitted, 2 bad
// input (nothing written), 3 written but not converged, not identified or inconsistent.
struct NetCalibrateArgs {
  std::string measured;                // MEASURED.yaml
  std::string config;                  // empty = data/scenarios/net_default.yaml
  std::vector<std::string> overrides;  // key.path=value, on CONFIG (the fit's start)
  std::string out;                     // empty = out/calibrate_<measured name>
  bool quiet = false;
};
int RunNetCalibrate(const NetCalibrateArgs& a);

struct ShootCommandArgs {
  std::string config;                  // empty = data/scenarios/shoot_default.yaml
  std::vector<std::string> overrides;  // key.path=value
  std::string out;                     // empty = out/<scenario name>
  bool quiet = false;
  bool full_window = false;            // capture.stop_at_verdict=false: the whole `duration`
  bool no_plots = false;               // no shot.png
  bool aim_given = false;              // --aim R: the target on the net centre's path at range R
  double aim = 0;                      // m along the gun axis
};
int RunShootCommand(const ShootCommandArgs& a);

// `netcatch shoot map`: capture maps (net/shoot_map.h).
struct ShootMapArgs {
  std::string config;                  // empty = data/scenarios/shoot_default.yaml
  std::vector<std::string> overrides;  // key.path=value
  std::string out;                     // empty = out/<scenario name>_map
  std::string range, offset, height = "0";  // LO:HI:N or one value, m
  int perturb = 0;                     // twins per point
  double jitter = 0.01;                // m, twins' target displacement radius
  int jobs = 1;
  bool quiet = false;
  bool no_plots = false;
};
int RunShootMapCommand(const ShootMapArgs& a);

struct EnvelopeBuildArgs {
  std::string config;                  // empty = data/scenarios/envelope_default.yaml
  std::vector<std::string> overrides;
  std::string out;                     // empty = data/envelope/<name>.json
  bool quiet = false;
};
int RunEnvelopeBuild(const EnvelopeBuildArgs& a);

struct EnvelopeValidateArgs {
  std::string config;                  // empty = data/scenarios/envelope_validate.yaml
  std::vector<std::string> overrides;
  std::string out;                     // empty = print only
  std::vector<std::string> from_runs;  // loop decision logs (validation.from_runs)
  bool quiet = false;
  bool no_plots = false;               // no envelope.png
};
int RunEnvelopeValidate(const EnvelopeValidateArgs& a);

struct EnvelopeReplayArgs {
  std::string folder;                  // an `envelope validate --out` folder
  long draw = -1;                      // the row of its draws.csv (column draw)
  std::string out;                     // empty = print only
  bool quiet = false;
  bool no_plots = false;
};
int RunEnvelopeReplay(const EnvelopeReplayArgs& a);

struct BenchShootArgs {
  std::string json;    // write figures here too
  bool quick = false;  // one repetition
  bool query_only = false;  // the contact-query replay alone (no timed shots)
  std::vector<std::string> overrides;  // --set key=value, applied to every shot (after the variant's)
};
int RunBenchShoot(const BenchShootArgs& a);

struct BenchNetArgs {
  std::string json;        // write figures here too
  bool quick = false;      // fewer repeats and a shorter flight (for smoke tests)
  double timeout = 120;    // s of wall time per integrator run
  std::vector<std::string> only;  // restrict to these method labels
  std::string scenario = "net_air";  // a data/scenarios name or a path
};
int RunBenchNet(const BenchNetArgs& a);

// `netcatch run`: one closed-loop pursuit trial (pursuit_command.cc).
struct RunCommandArgs {
  std::string scenario;                // name in data/scenarios or a path; empty = pursuit_default
  std::vector<std::string> overrides;  // key.path=value
  std::string out;                     // empty = out/<scenario name>
  long long seed = -1;                 // -1 = the scenario's seed
  double timeout = 0;                  // s of wall time, 0 = none: the run ends with status timeout
  bool quiet = false;
  bool no_plots = false;
};
int RunPursuitCommand(const RunCommandArgs& a);

// `netcatch batch`: seeded Monte Carlo trials in parallel (pursuit_command.cc).
struct BatchCommandArgs {
  std::string scenario;
  std::vector<std::string> overrides;
  std::string out;       // empty = out/<scenario name>_batch
  int trials = 100;
  int jobs = 1;
  long long seed = -1;   // base seed; trial i uses base + i
  double timeout = 0;    // s of wall time for the whole batch, 0 = none (RunBatch's cancel)
  bool quiet = false;
};
int RunBatchCommand(const BatchCommandArgs& a);

// `netcatch bench pursuit`: real-time factor of paper_sim and the paper_field batch time.
struct BenchPursuitArgs {
  std::string json;
  bool quick = false;    // fewer repeats, a 10-trial batch (smoke test)
  int trials = 100;
  int jobs = 2;
};
int RunBenchPursuit(const BenchPursuitArgs& a);
struct VisionCommandArgs {
  std::string config;                  // empty = data/scenarios/vision_default.yaml
  std::vector<std::string> overrides;  // key.path=value
  std::string out;                     // empty = out/vision_eval
  bool quiet = false;
};
int RunVisionEval(const VisionCommandArgs& a);

struct VisionDatasetArgs {
  std::string config;                  // empty = data/scenarios/vision_default.yaml
  std::vector<std::string> overrides;
  std::string out;                     // empty = out/vision_dataset
  int frames = 100;                    // images to write
  bool quiet = false;
};
int RunVisionDataset(const VisionDatasetArgs& a);

struct BenchVisionArgs {
  std::string json;                 // write figures here too
  bool quick = false;               // fewer repeats (smoke tests)
  int threads = 1;                  // LP_NUM_THREADS for llvmpipe (-1: leave the environment alone)
  std::string backend = "osmesa";   // osmesa | egl
};
int RunBenchVision(const BenchVisionArgs& a);

/// `netcatch bench vision-loop`: the closed loop with vision bearings vs synthetic (bench_vision_loop.cc).
struct BenchVisionLoopArgs {
  std::string json;                     // write figures here too
  bool quick = false;                   // 2 cameras, 1.5 s (smoke test)
  std::string scenario = "paper_field"; // a data/scenarios name or a path
  std::vector<std::string> overrides;   // key.path=value, applied before the bench's own
  int cameras = 4;                      // pursuers.count
  double hz = 30;                       // camera (= estimation) rate; 0 = the scenario's
  double duration = 20;                 // s simulated
  int threads = 1;                      // LP_NUM_THREADS for llvmpipe (-1: leave the environment alone)
};
int RunBenchVisionLoop(const BenchVisionLoopArgs& a);

}  // namespace netcatch::apps
