// netcatch — command-line entry point.
//
//   netcatch net [CONFIG.yaml] [--set key=value ...] [--out DIR]   one full-net shot
//   netcatch bench net [--json FILE] [--quick]                      integrator benchmark
//   netcatch vision eval [CONFIG.yaml] [--set k=v] [--out DIR]      detector/bearing evaluation
//   netcatch vision dataset [CONFIG.yaml] --frames N --out DIR      YOLO-labelled renders
//   netcatch bench vision [--json FILE] [--threads N]               render / detect frames per second
#include <iostream>

#include <CLI/CLI.hpp>

#include "commands.h"

int main(int argc, char** argv) {
  CLI::App app{"netcatch: cooperative drone-on-drone net capture simulator"};
  app.require_subcommand(1);

  netcatch::apps::NetCommandArgs net;
  auto* cnet = app.add_subcommand("net", "simulate one free-flight shot of the full net");
  cnet->add_option("config", net.config, "scenario YAML (default: data/scenarios/net_default.yaml)");
  cnet->add_option("--set", net.overrides, "override a config key: key.path=value (repeatable)")
      ->allow_extra_args(false);
  cnet->add_option("--out", net.out, "output folder (default: out/<scenario name>)");
  cnet->add_flag("--quiet", net.quiet, "print only errors");

  auto* cbench = app.add_subcommand("bench", "benchmarks (figures printed, never asserted)");
  cbench->require_subcommand(1);
  netcatch::apps::BenchNetArgs bnet;
  auto* cbnet = cbench->add_subcommand("net", "RHS/Jacobian cost and 1 s of the default shot per integrator");
  cbnet->add_option("--json", bnet.json, "also write the figures to this JSON file");
  cbnet->add_flag("--quick", bnet.quick, "short run (smoke test)");
  cbnet->add_option("--timeout", bnet.timeout, "wall-time limit per integrator run, s");
  cbnet->add_option("--only", bnet.only, "run only these method labels");
  cbnet->add_option("--scenario", bnet.scenario, "scenario name in data/scenarios or a path (default net_air)");

#ifdef NETCATCH_HAS_RENDER
  netcatch::apps::VisionCommandArgs veval;
  netcatch::apps::VisionDatasetArgs vdata;
  auto* cvision = app.add_subcommand("vision", "the vision pipeline: renderer, detector, bearings");
  cvision->require_subcommand(1);
  auto* cveval = cvision->add_subcommand("eval", "detection recall/precision, bearing error and fps on seeded sequences");
  cveval->add_option("config", veval.config, "config YAML (default: data/scenarios/vision_default.yaml)");
  cveval->add_option("--set", veval.overrides, "override a config key: key.path=value (repeatable)")->allow_extra_args(false);
  cveval->add_option("--out", veval.out, "output folder (default: out/vision_eval)");
  cveval->add_flag("--quiet", veval.quiet, "print only errors");
  auto* cvdata = cvision->add_subcommand("dataset", "rendered images with YOLO labels and a dataset YAML");
  cvdata->add_option("config", vdata.config, "config YAML (default: data/scenarios/vision_default.yaml)");
  cvdata->add_option("--set", vdata.overrides, "override a config key: key.path=value (repeatable)")->allow_extra_args(false);
  cvdata->add_option("--frames", vdata.frames, "number of images");
  cvdata->add_option("--out", vdata.out, "output folder (default: out/vision_dataset)");
  cvdata->add_flag("--quiet", vdata.quiet, "print only errors");
  netcatch::apps::BenchVisionArgs bvis;
  auto* cbvis = cbench->add_subcommand("vision", "renderer and detector frames per second");
  cbvis->add_option("--json", bvis.json, "also write the figures to this JSON file");
  cbvis->add_flag("--quick", bvis.quick, "short run (smoke test)");
  cbvis->add_option("--threads", bvis.threads, "LP_NUM_THREADS for llvmpipe (default 1; -1 keeps the environment's)");
  cbvis->add_option("--backend", bvis.backend, "osmesa | egl")->check(CLI::IsMember({"osmesa", "egl"}));
#endif

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }
  try {
    if (cnet->parsed()) return netcatch::apps::RunNetCommand(net);
    if (cbnet->parsed()) return netcatch::apps::RunBenchNet(bnet);
#ifdef NETCATCH_HAS_RENDER
    if (cveval->parsed()) return netcatch::apps::RunVisionEval(veval);
    if (cvdata->parsed()) return netcatch::apps::RunVisionDataset(vdata);
    if (cbvis->parsed()) return netcatch::apps::RunBenchVision(bvis);
#endif
  } catch (const std::exception& e) {
    std::cerr << "netcatch: internal error: " << e.what() << "\n";
    return 1;
  }
  return 1;
}
