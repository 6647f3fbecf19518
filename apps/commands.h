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

struct BenchNetArgs {
  std::string json;        // write figures here too
  bool quick = false;      // fewer repeats and a shorter flight (for smoke tests)
  double timeout = 120;    // s of wall time per integrator run
  std::vector<std::string> only;  // restrict to these method labels
  std::string scenario = "net_air";  // a data/scenarios name or a path
};
int RunBenchNet(const BenchNetArgs& a);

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

}  // namespace netcatch::apps
