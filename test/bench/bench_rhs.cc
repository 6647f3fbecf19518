// Micro-benchmarks (google-benchmark) of the net's right-hand side and Jacobian on the default
// 365-node net in a stretched state (most threads taut). Figures only; nothing is asserted.
//   build/test/bench/bench_rhs [--benchmark_filter=...]
#include <benchmark/benchmark.h>

#include "netcatch/core/config.h"
#include "netcatch/net/envelope.h"
#include "netcatch/net/envelope_table.h"
#include "netcatch/net/net_dynamics.h"
#include "netcatch/net/net_shot.h"

namespace {

struct Fixture {
  netcatch::NetModel model;
  std::vector<double> y, ydot, jac;
  explicit Fixture(const std::string& drag) {
    YAML::Node root(YAML::NodeType::Map);
    netcatch::ApplyOverrides(root, {"net.drag_model=" + drag, "net.drag_coefficient=1.2"});
    const auto cfg = netcatch::ReadConfig<netcatch::NetShotConfig>(root);
    model = netcatch::BuildNetModel(cfg.net, cfg.gravity);
    y = netcatch::FoldedLaunchState(model, cfg.net, cfg.launch);
    for (int i = 0; i < 3 * model.num_nodes; ++i) y[i] *= 10.5;  // opened: grid threads taut
    ydot.resize(y.size());
  }
};

const char* kDrag[] = {"none", "paper", "air"};

void BM_Rhs(benchmark::State& st) {
  Fixture f(kDrag[st.range(0)]);
  netcatch::NetDynamics dyn(f.model);
  for (auto _ : st) {
    dyn.Rhs(0, f.y.data(), f.ydot.data());
    benchmark::DoNotOptimize(f.ydot.data());
  }
  st.SetLabel(kDrag[st.range(0)]);
}
BENCHMARK(BM_Rhs)->DenseRange(0, 2);

void BM_RhsReference(benchmark::State& st) {
  Fixture f(kDrag[st.range(0)]);
  netcatch::NetDynamics dyn(f.model);
  const int n3 = 3 * f.model.num_nodes;
  for (auto _ : st) {
    dyn.AccelerationReference(f.y.data(), f.y.data() + n3, f.ydot.data() + n3);
    benchmark::DoNotOptimize(f.ydot.data());
  }
  st.SetLabel(kDrag[st.range(0)]);
}
BENCHMARK(BM_RhsReference)->DenseRange(0, 2);

void BM_Jacobian(benchmark::State& st) {
  Fixture f(kDrag[st.range(0)]);
  netcatch::NetDynamics dyn(f.model);
  f.jac.resize(dyn.JacobianNnz());
  for (auto _ : st) {
    dyn.JacobianValues(0, f.y.data(), f.jac.data());
    benchmark::DoNotOptimize(f.jac.data());
  }
  st.SetLabel(kDrag[st.range(0)]);
}
BENCHMARK(BM_Jacobian)->DenseRange(0, 2);

// The flying-envelope decision on the corner track of the default shot (no table interpolation
// yet): the paper's static test and the time-of-flight test, on a fixed cycle of target states.
const netcatch::EnvelopeModel& Envelope() {
  static const netcatch::EnvelopeModel model = [] {
    YAML::Node root(YAML::NodeType::Map);
    netcatch::ApplyOverrides(root, {"duration=0.5", "solver.method=explicit"});
    const auto cfg = netcatch::ReadConfig<netcatch::NetShotConfig>(root);
    return netcatch::EnvelopeModel(netcatch::CornerTrackFromShot(netcatch::SimulateNet(cfg), cfg.launch));
  }();
  return model;
}

std::vector<Eigen::Vector3d> Targets() {
  std::vector<Eigen::Vector3d> p;
  for (int i = 0; i < 64; ++i) p.emplace_back(0.5 + 0.15 * i, 0.05 * ((i * 7) % 21 - 10), 0.05 * ((i * 11) % 21 - 10));
  return p;
}

void BM_EnvelopeStatic(benchmark::State& st) {
  const auto& m = Envelope();
  const auto p = Targets();
  std::size_t i = 0;
  int hits = 0;
  for (auto _ : st) {
    hits += m.CapturableStatic(p[i++ & 63]);
    benchmark::DoNotOptimize(hits);
  }
  st.counters["A_faces"] = static_cast<double>(m.A().num_faces());
  st.counters["B_faces"] = static_cast<double>(m.B().num_faces());
}
BENCHMARK(BM_EnvelopeStatic);

void BM_EnvelopeTimeOfFlight(benchmark::State& st) {
  const auto& m = Envelope();
  const auto p = Targets();
  std::size_t i = 0;
  double acc = 0;
  for (auto _ : st) {
    acc += m.CaptureTimeOfFlight(p[i & 63], Eigen::Vector3d(-2.0 + 0.1 * (i & 15), 1.0, 0.0));
    ++i;
    benchmark::DoNotOptimize(acc);
  }
}
BENCHMARK(BM_EnvelopeTimeOfFlight);

// The decisions through the shipped lookup table (data/envelope/default.json), interpolation
// included: each query interpolates at its own launch conditions (varying, off-node; 3 of the 4
// axes vary -> 8 nodes per query), as a pursuer's control step does.
const netcatch::EnvelopeTable& Table() {
  static const netcatch::EnvelopeTable t =
      netcatch::EnvelopeTable::Load(netcatch::DataDir() + "/envelope/default.json");
  return t;
}

std::vector<netcatch::LaunchConditions> Conditions() {
  std::vector<netcatch::LaunchConditions> c;
  for (int i = 0; i < 64; ++i) c.push_back({-1.7 + 0.11 * i, -1.5 + 0.047 * i, 1.9 - 0.059 * i, 0.0});
  return c;
}

void BM_TableStatic(benchmark::State& st) {
  const auto& t = Table();
  const auto p = Targets();
  const auto c = Conditions();
  std::size_t i = 0;
  int hits = 0;
  for (auto _ : st) {
    hits += t.CapturableStatic(c[(i * 5) & 63], p[i & 63]);
    ++i;
    benchmark::DoNotOptimize(hits);
  }
}
BENCHMARK(BM_TableStatic);

void BM_TableTimeOfFlight(benchmark::State& st) {
  const auto& t = Table();
  const auto p = Targets();
  const auto c = Conditions();
  std::size_t i = 0;
  double acc = 0;
  for (auto _ : st) {
    acc += t.CaptureTimeOfFlight(c[(i * 5) & 63], p[i & 63], Eigen::Vector3d(-2.0 + 0.1 * (i & 15), 1.0, 0.0));
    ++i;
    benchmark::DoNotOptimize(acc);
  }
}
BENCHMARK(BM_TableTimeOfFlight);

// The rim test (issue 10) through the loop's table (data/envelope/loop.json: 4 varying axes ->
// 16 nodes per query, pitch included), each query at its own conditions.
const netcatch::EnvelopeTable& LoopTable() {
  static const netcatch::EnvelopeTable t = netcatch::EnvelopeTable::Load(netcatch::DataDir() + "/envelope/loop.json");
  return t;
}

// One decision of the loop's table per iteration, each at its own launch conditions and target.
template <class Decide>
void LoopTableDecisions(benchmark::State& st, const Decide& decide) {
  const auto& t = LoopTable();
  const auto p = Targets();
  std::vector<netcatch::LaunchConditions> c;
  for (int i = 0; i < 64; ++i) c.push_back({-4.7 + 0.15 * i, 4.5 - 0.14 * i, 1.2 - 0.037 * i, 0.0, 28.0 + 0.5 * i});
  std::size_t i = 0;
  double acc = 0;
  for (auto _ : st) {
    acc += decide(t, c[(i * 5) & 63], p[i & 63], Eigen::Vector3d(-2.0 + 0.1 * (i & 15), 1.0, 0.0));
    ++i;
    benchmark::DoNotOptimize(acc);
  }
}

void BM_LoopTableRim(benchmark::State& st) {
  LoopTableDecisions(st, [](const netcatch::EnvelopeTable& t, const netcatch::LaunchConditions& c,
                            const Eigen::Vector3d& p, const Eigen::Vector3d& v) { return t.CaptureRim(c, p, v); });
}
BENCHMARK(BM_LoopTableRim);

// The sheet test (issue 10): the rim test's crossing with the knot sheet's reach (loop.json).
void BM_LoopTableSheet(benchmark::State& st) {
  LoopTableDecisions(st, [](const netcatch::EnvelopeTable& t, const netcatch::LaunchConditions& c,
                            const Eigen::Vector3d& p, const Eigen::Vector3d& v) { return t.CaptureSheet(c, p, v); });
}
BENCHMARK(BM_LoopTableSheet);

void BM_LoopTableTimeOfFlight(benchmark::State& st) {
  LoopTableDecisions(st, [](const netcatch::EnvelopeTable& t, const netcatch::LaunchConditions& c,
                            const Eigen::Vector3d& p, const Eigen::Vector3d& v) { return t.CaptureTimeOfFlight(c, p, v); });
}
BENCHMARK(BM_LoopTableTimeOfFlight);

}  // namespace

BENCHMARK_MAIN();
