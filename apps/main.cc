// netcatch — command-line entry point.
//
//   netcatch net [CONFIG.yaml] [--set key=value ...] [--out DIR]   one full-net shot
//   netcatch net calibrate MEASURED.yaml [CONFIG.yaml] [--set k=v] [--out DIR]  fit the launch to a measured shot
//   netcatch shoot [CONFIG.yaml] [--set key=value ...] [--out DIR] [--full-window] [--aim R]
//                                                                  a shot at a target + verdict
//   netcatch shoot map [CONFIG.yaml] --range R1:R2:N --offset Y1:Y2:N [--height Z1:Z2:N]
//                  [--perturb K] [--jobs J] [--out DIR]            capture map
//   netcatch bench net [--json FILE] [--quick]                      integrator benchmark
//   netcatch run [SCENARIO] [--seed N] [--set k=v ...] [--out DIR] [--timeout S]  one closed-loop pursuit trial
//   netcatch batch [SCENARIO] --trials N [--jobs J] [--out DIR] [--timeout S]     Monte Carlo pursuit trials
//   netcatch bench pursuit [--json FILE]                             pursuit-loop speed
//   netcatch vision eval [CONFIG.yaml] [--set k=v] [--out DIR]      detector/bearing evaluation
//   netcatch vision dataset [CONFIG.yaml] --frames N --out DIR      YOLO-labelled renders
//   netcatch bench vision [--json FILE] [--threads N]               render / detect frames per second
//   netcatch bench vision-loop [--json FILE] [--cameras N] [--hz F]  closed loop with vision: real-time factor
#include <iostream>

#include <CLI/CLI.hpp>

#include "commands.h"
#ifdef NETCATCH_HAS_RENDER
#include "netcatch/vision_bridge/vision_sensor.h"
#endif

int main(int argc, char** argv) {
  CLI::App app{"netcatch: cooperative drone-on-drone net capture simulator"};
#ifdef NETCATCH_HAS_RENDER
  netcatch::vision_bridge::RegisterVisionSensor();  // sensing.model: vision
#endif
  app.require_subcommand(1);

  netcatch::apps::NetCommandArgs net;
  auto* cnet = app.add_subcommand("net", "simulate one free-flight shot of the full net");
  cnet->add_option("config", net.config, "scenario YAML (default: data/scenarios/net_default.yaml)");
  cnet->add_option("--set", net.overrides, "override a config key: key.path=value (repeatable)")
      ->allow_extra_args(false);
  cnet->add_option("--out", net.out, "output folder (default: out/<scenario name>)");
  cnet->add_flag("--quiet", net.quiet, "print only errors");

  netcatch::apps::NetCalibrateArgs ncal;
  auto* ccal = cnet->add_subcommand("calibrate", "fit the launch (spread, speeds, drag) to a measured shot");
  ccal->add_option("measured", ncal.measured, "measurement YAML (format: README, data/calibration/)")->required();
  ccal->add_option("config", ncal.config, "net shot YAML to start from (default: data/scenarios/net_default.yaml)");
  ccal->add_option("--set", ncal.overrides, "override a config key: key.path=value (repeatable)")
      ->allow_extra_args(false);
  ccal->add_option("--out", ncal.out, "output folder: calibrated.yaml, fit.json (default: out/calibrate_<name>)");
  ccal->add_flag("--quiet", ncal.quiet, "print only errors");

  netcatch::apps::ShootCommandArgs shoot;
  auto* cshoot = app.add_subcommand("shoot", "a net shot at a rigid target: full net + contact + capture verdict");
  cshoot->add_option("config", shoot.config, "scenario YAML (default: data/scenarios/shoot_default.yaml)");
  cshoot->add_option("--set", shoot.overrides, "override a config key: key.path=value (repeatable)")
      ->allow_extra_args(false);
  cshoot->add_option("--out", shoot.out, "output folder (default: out/<scenario name>)");
  cshoot->add_flag("--quiet", shoot.quiet, "print only errors");
  cshoot->add_flag("--full-window", shoot.full_window,
                   "run the whole `duration` window (capture.stop_at_verdict=false); by default the shot "
                   "ends at its verdict");
  cshoot->add_flag("--no-plots", shoot.no_plots, "do not draw shot.png");
  cshoot->add_option("--aim", shoot.aim,
                     "place the target on the net centre's path at this range (m along the gun axis), "
                     "at the time the centre gets there (a moving target starts where it must)");
  netcatch::apps::ShootMapArgs smap;
  auto* csmap = cshoot->add_subcommand("map", "capture map: a grid of target positions round the net centre's "
                                              "path at each range, each shot to its verdict, in parallel");
  csmap->add_option("config", smap.config, "scenario YAML (default: data/scenarios/shoot_default.yaml)");
  csmap->add_option("--set", smap.overrides, "override a config key: key.path=value (repeatable)")
      ->allow_extra_args(false);
  csmap->add_option("--range", smap.range, "ranges along the gun axis, m: R1:R2:N or R")->required();
  csmap->add_option("--offset", smap.offset, "offsets from the aim point along y_S (left), m: Y1:Y2:N or Y")
      ->required();
  csmap->add_option("--height", smap.height, "offsets along z_S (up), m: Z1:Z2:N or Z (default 0)");
  csmap->add_option("--perturb", smap.perturb, "perturbed twins per point (capture probability; default 0)");
  csmap->add_option("--jitter", smap.jitter, "radius of the twins' target displacement, m (default 0.01)");
  csmap->add_option("--jobs", smap.jobs, "parallel threads (default 1)");
  csmap->add_option("--out", smap.out, "output folder (default: out/<scenario name>_map)");
  csmap->add_flag("--quiet", smap.quiet, "print only errors");
  csmap->add_flag("--no-plots", smap.no_plots, "do not draw the map pictures");

  auto* cenv = app.add_subcommand("envelope", "lookup tables of the flying envelope and their validation");
  cenv->require_subcommand(1);
  netcatch::apps::EnvelopeBuildArgs ebuild;
  auto* cebuild = cenv->add_subcommand("build", "sweep the launch grid with the full net and write a table");
  cebuild->add_option("config", ebuild.config, "table YAML (default: data/scenarios/envelope_default.yaml)");
  cebuild->add_option("--set", ebuild.overrides, "override a config key: key.path=value (repeatable)")
      ->allow_extra_args(false);
  cebuild->add_option("--out", ebuild.out, "table file (default: data/envelope/<name>.json)");
  cebuild->add_flag("--quiet", ebuild.quiet, "print only errors");
  netcatch::apps::EnvelopeValidateArgs evalid;
  auto* cevalid = cenv->add_subcommand("validate", "envelope decisions against the full net + contact verdict");
  cevalid->add_option("config", evalid.config, "validation YAML (default: data/scenarios/envelope_validate.yaml)");
  cevalid->add_option("--set", evalid.overrides, "override a config key: key.path=value (repeatable)")
      ->allow_extra_args(false);
  cevalid->add_option("--out", evalid.out, "output folder: summary.json, draws.csv, envelope.png");
  cevalid->add_option("--from-runs", evalid.from_runs,
                      "validate on the loop's decision states: run / batch folders written with "
                      "output.decision_states: true (each folder scored and reported apart too)")
      ->expected(1, -1);
  cevalid->add_flag("--quiet", evalid.quiet, "print only errors");
  cevalid->add_flag("--no-plots", evalid.no_plots, "do not draw envelope.png");
  netcatch::apps::EnvelopeReplayArgs erep;
  auto* cerep = cenv->add_subcommand("replay", "rerun one draw of an `envelope validate --out` folder (exit 3 if "
                                               "its verdict differs from draws.csv)");
  cerep->add_option("folder", erep.folder, "the validate --out folder (config.resolved.yaml, draws.csv)")->required();
  cerep->add_option("--draw", erep.draw, "the draw: its row (column draw) of draws.csv, from 0")->required();
  cerep->add_option("--out", erep.out, "write the shot here as `netcatch shoot` does (and shot.png)");
  cerep->add_flag("--quiet", erep.quiet, "print only errors");
  cerep->add_flag("--no-plots", erep.no_plots, "do not draw shot.png");

  auto* cbench = app.add_subcommand("bench", "benchmarks (figures printed, never asserted)");
  cbench->require_subcommand(1);
  netcatch::apps::BenchNetArgs bnet;
  netcatch::apps::BenchShootArgs bshoot;
  auto* cbshoot = cbench->add_subcommand("shoot", "the cost of contact: shots at a target vs the free flight");
  cbshoot->add_option("--json", bshoot.json, "also write the figures to this JSON file");
  cbshoot->add_flag("--quick", bshoot.quick, "one repetition, the shots of the first variant only (smoke test)");
  cbshoot->add_flag("--query-only", bshoot.query_only, "only the contact-query replay (part 2), no timed shots");
  cbshoot->add_option("--set", bshoot.overrides, "override a config key of every shot: key.path=value (repeatable)")
      ->allow_extra_args(false);
  auto* cbnet = cbench->add_subcommand("net", "RHS/Jacobian cost and 1 s of the default shot per integrator");
  cbnet->add_option("--json", bnet.json, "also write the figures to this JSON file");
  cbnet->add_flag("--quick", bnet.quick, "short run (smoke test)");
  cbnet->add_option("--timeout", bnet.timeout, "wall-time limit per integrator run, s");
  cbnet->add_option("--only", bnet.only, "run only these method labels");
  cbnet->add_option("--scenario", bnet.scenario, "scenario name in data/scenarios or a path (default net_air)");

  netcatch::apps::RunCommandArgs run;
  auto* crun = app.add_subcommand("run", "one closed-loop pursuit trial (pursuers, target, estimation, auto-fire)");
  crun->add_option("scenario", run.scenario, "scenario name in data/scenarios or a path (default: pursuit_default)");
  crun->add_option("--set", run.overrides, "override a config key: key.path=value (repeatable)")->allow_extra_args(false);
  crun->add_option("--out", run.out, "output folder (default: out/<scenario name>)");
  crun->add_option("--seed", run.seed, "run seed (default: the scenario's seed)");
  crun->add_option("--timeout", run.timeout,
                   "wall-time limit, s: the run ends there with status timeout, its outputs written (exit 3)")
      ->check(CLI::NonNegativeNumber);
  crun->add_flag("--quiet", run.quiet, "print only errors");
  crun->add_flag("--no-plots", run.no_plots, "do not make the PNG plots");

  netcatch::apps::BatchCommandArgs batch;
  auto* cbatch = app.add_subcommand("batch", "seeded Monte Carlo pursuit trials in parallel");
  cbatch->add_option("scenario", batch.scenario, "scenario name in data/scenarios or a path (default: pursuit_default)");
  cbatch->add_option("--set", batch.overrides, "override a config key: key.path=value (repeatable)")->allow_extra_args(false);
  cbatch->add_option("--out", batch.out, "output folder (default: out/<scenario name>_batch)");
  cbatch->add_option("--trials", batch.trials, "number of trials")->check(CLI::PositiveNumber);
  cbatch->add_option("--jobs", batch.jobs, "parallel threads")->check(CLI::PositiveNumber);
  cbatch->add_option("--seed", batch.seed, "base seed: trial i uses seed + i (default: the scenario's seed)");
  cbatch->add_option("--timeout", batch.timeout,
                     "wall-time limit of the whole batch, s: running trials end with status timeout, the rest "
                     "are not started; summary written (exit 3)")
      ->check(CLI::NonNegativeNumber);
  cbatch->add_flag("--quiet", batch.quiet, "print only errors");

  netcatch::apps::BenchPursuitArgs bpur;
  auto* cbpur = cbench->add_subcommand("pursuit", "real-time factor of paper_sim; paper_field batch time");
  cbpur->add_option("--json", bpur.json, "also write the figures to this JSON file");
  cbpur->add_flag("--quick", bpur.quick, "short run (smoke test)");
  cbpur->add_option("--trials", bpur.trials, "paper_field batch trials")->check(CLI::PositiveNumber);
  cbpur->add_option("--jobs", bpur.jobs, "paper_field batch threads")->check(CLI::PositiveNumber);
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
  netcatch::apps::BenchVisionLoopArgs bvloop;
  auto* cbvloop = cbench->add_subcommand("vision-loop", "closed pursuit loop with vision bearings: real-time factor");
  cbvloop->add_option("--json", bvloop.json, "also write the figures to this JSON file");
  cbvloop->add_flag("--quick", bvloop.quick, "2 cameras, 1.5 s (smoke test)");
  cbvloop->add_option("--scenario", bvloop.scenario, "scenario name in data/scenarios or a path (default paper_field)");
  cbvloop->add_option("--set", bvloop.overrides, "override a config key: key.path=value (repeatable)")->allow_extra_args(false);
  cbvloop->add_option("--cameras", bvloop.cameras, "number of pursuers (cameras)")->check(CLI::PositiveNumber);
  cbvloop->add_option("--hz", bvloop.hz, "camera = estimation rate, Hz (0: the scenario's)")->check(CLI::NonNegativeNumber);
  cbvloop->add_option("--duration", bvloop.duration, "simulated seconds")->check(CLI::PositiveNumber);
  cbvloop->add_option("--threads", bvloop.threads, "LP_NUM_THREADS for llvmpipe (default 1; -1 keeps the environment's)");
#endif

  try {
    app.parse(argc, argv);
  } catch (const CLI::RequiredError& e) {
    // `netcatch`, `netcatch bench`, `netcatch envelope` without their subcommand: the usage of the
    // deepest command given, on stderr, and exit 2 (bad input) as for any other argument error.
    CLI::App* deepest = &app;
    for (auto subs = deepest->get_subcommands(); !subs.empty(); subs = deepest->get_subcommands())
      deepest = subs.front();
    std::cerr << "netcatch: " << e.what() << "\n\n" << deepest->help();
    return 2;
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }
  try {
    if (ccal->parsed()) return netcatch::apps::RunNetCalibrate(ncal);
    if (cnet->parsed()) return netcatch::apps::RunNetCommand(net);
    if (csmap->parsed()) return netcatch::apps::RunShootMapCommand(smap);
    if (cshoot->parsed()) {
      shoot.aim_given = cshoot->count("--aim") > 0;
      return netcatch::apps::RunShootCommand(shoot);
    }
    if (cebuild->parsed()) return netcatch::apps::RunEnvelopeBuild(ebuild);
    if (cevalid->parsed()) return netcatch::apps::RunEnvelopeValidate(evalid);
    if (cerep->parsed()) return netcatch::apps::RunEnvelopeReplay(erep);
    if (cbshoot->parsed()) return netcatch::apps::RunBenchShoot(bshoot);
    if (cbnet->parsed()) return netcatch::apps::RunBenchNet(bnet);
    if (crun->parsed()) return netcatch::apps::RunPursuitCommand(run);
    if (cbatch->parsed()) return netcatch::apps::RunBatchCommand(batch);
    if (cbpur->parsed()) return netcatch::apps::RunBenchPursuit(bpur);
#ifdef NETCATCH_HAS_RENDER
    if (cveval->parsed()) return netcatch::apps::RunVisionEval(veval);
    if (cvdata->parsed()) return netcatch::apps::RunVisionDataset(vdata);
    if (cbvis->parsed()) return netcatch::apps::RunBenchVision(bvis);
    if (cbvloop->parsed()) return netcatch::apps::RunBenchVisionLoop(bvloop);
#endif
  } catch (const std::exception& e) {
    std::cerr << "netcatch: internal error: " << e.what() << "\n";
    return 1;
  }
  return 1;
}
