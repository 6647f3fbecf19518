// netcatch — command-line entry point.
//
//   netcatch net [CONFIG.yaml] [--set key=value ...] [--out DIR]   one full-net shot
//   netcatch shoot [CONFIG.yaml] [--set key=value ...] [--out DIR] a shot at a target + verdict
//   netcatch bench net [--json FILE] [--quick]                      integrator benchmark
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

  netcatch::apps::ShootCommandArgs shoot;
  auto* cshoot = app.add_subcommand("shoot", "a net shot at a rigid target: full net + contact + capture verdict");
  cshoot->add_option("config", shoot.config, "scenario YAML (default: data/scenarios/shoot_default.yaml)");
  cshoot->add_option("--set", shoot.overrides, "override a config key: key.path=value (repeatable)")
      ->allow_extra_args(false);
  cshoot->add_option("--out", shoot.out, "output folder (default: out/<scenario name>)");
  cshoot->add_flag("--quiet", shoot.quiet, "print only errors");

  auto* cbench = app.add_subcommand("bench", "benchmarks (figures printed, never asserted)");
  cbench->require_subcommand(1);
  netcatch::apps::BenchNetArgs bnet;
  auto* cbnet = cbench->add_subcommand("net", "RHS/Jacobian cost and 1 s of the default shot per integrator");
  cbnet->add_option("--json", bnet.json, "also write the figures to this JSON file");
  cbnet->add_flag("--quick", bnet.quick, "short run (smoke test)");
  cbnet->add_option("--timeout", bnet.timeout, "wall-time limit per integrator run, s");
  cbnet->add_option("--only", bnet.only, "run only these method labels");
  cbnet->add_option("--scenario", bnet.scenario, "scenario name in data/scenarios or a path (default net_air)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }
  try {
    if (cnet->parsed()) return netcatch::apps::RunNetCommand(net);
    if (cshoot->parsed()) return netcatch::apps::RunShootCommand(shoot);
    if (cbnet->parsed()) return netcatch::apps::RunBenchNet(bnet);
  } catch (const std::exception& e) {
    std::cerr << "netcatch: internal error: " << e.what() << "\n";
    return 1;
  }
  return 1;
}
