// bench_estimation — one estimation step of 4 pursuers (predict, broadcast, receive, update) for
// each estimator on the paper_sim stream (ring of one neighbour, 0.01 rad). Deterministic inputs;
// speed is shown, never asserted.
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "netcatch/pursuit/estimators.h"
#include "netcatch/pursuit/stream.h"

namespace {
using namespace netcatch::pursuit;

const std::vector<StreamStep>& Stream() {
  static const std::vector<StreamStep> s = [] {
    PaperSimStreamParams p;
    p.duration = 60;
    return MakePaperSimStream(p, 1);
  }();
  return s;
}

void BM_EstimationStep(benchmark::State& state, const std::string& method, const std::string& prediction) {
  EstimationParams e;
  e.method = method;
  e.stt.prediction = prediction;
  const auto& stream = Stream();
  auto net = MakeEstimationNetwork(e, {}, 4);
  std::mt19937_64 rng(1);
  std::size_t k = 0;
  double t = 0;
  for (auto _ : state) {
    // Cycle through the stream's bearings with a continuing clock (the estimate stays finite:
    // the jump at the wrap is a single outlier step).
    net->Step(t, 0.1, stream[k].bearings, rng);
    benchmark::DoNotOptimize(net->Estimate(0));
    t += 0.1;
    if (++k == stream.size()) k = 0;
  }
  state.SetItemsProcessed(state.iterations() * 4);  // pursuer-steps
}

BENCHMARK_CAPTURE(BM_EstimationStep, stt_printed, std::string("stt"), std::string("printed"));
BENCHMARK_CAPTURE(BM_EstimationStep, stt_code, std::string("stt"), std::string("code"));
BENCHMARK_CAPTURE(BM_EstimationStep, plkf, std::string("plkf"), std::string("printed"));
BENCHMARK_CAPTURE(BM_EstimationStep, ckf, std::string("ckf"), std::string("printed"));
BENCHMARK_CAPTURE(BM_EstimationStep, cmkf, std::string("cmkf"), std::string("printed"));
}  // namespace

BENCHMARK_MAIN();
