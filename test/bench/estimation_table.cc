// estimation_table — position RMSE of every estimator on the paper_sim bearing stream
// (pursuit/stream.h), median over seeds, for the settings in data/estimation/README.md.
// Usage: estimation_table [n_seeds=10] [duration_s=60]. Prints a Markdown table; not a test.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "netcatch/core/rng.h"
#include "netcatch/pursuit/estimators.h"
#include "netcatch/pursuit/stream.h"

using namespace netcatch::pursuit;

namespace {
struct Row {
  std::string label;
  EstimationParams est;
  CommsParams comms;
};

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}
}  // namespace

int main(int argc, char** argv) {
  const int seeds = argc > 1 ? std::atoi(argv[1]) : 10;
  const double duration = argc > 2 ? std::atof(argv[2]) : 60.0;
  std::vector<Row> rows;
  auto add = [&](std::string label, auto edit) {
    Row r{std::move(label), {}, {}};
    edit(r.est, r.comms);
    rows.push_back(std::move(r));
  };
  add("stt printed gamma1=8 (default)", [](auto&, auto&) {});
  add("stt printed gamma1=6.25 (authors' constant)", [](auto& e, auto&) { e.stt.gamma1 = 6.25; });
  add("stt printed gamma1=7", [](auto& e, auto&) { e.stt.gamma1 = 7; });
  add("stt printed gamma1=10", [](auto& e, auto&) { e.stt.gamma1 = 10; });
  add("stt printed gamma1=12", [](auto& e, auto&) { e.stt.gamma1 = 12; });
  add("stt code gamma1=6.25 (authors' code)", [](auto& e, auto&) { e.stt.prediction = "code"; e.stt.gamma1 = 6.25; });
  add("stt code gamma1=8", [](auto& e, auto&) { e.stt.prediction = "code"; });
  add("stt loss 30%", [](auto&, auto& c) { c.loss_probability = 0.3; });
  add("stt loss 60%", [](auto&, auto& c) { c.loss_probability = 0.6; });
  add("stt latency 0.2 s", [](auto&, auto& c) { c.latency = 0.2; });
  add("stt ring 2 neighbours", [](auto&, auto& c) { c.ring_neighbours = 2; });
  add("stt complete graph", [](auto&, auto& c) { c.topology = "complete"; });
  add("plkf (own bearings only)", [](auto& e, auto&) { e.method = "plkf"; });
  add("ckf (centralised)", [](auto& e, auto&) { e.method = "ckf"; });
  add("cmkf (KCF)", [](auto& e, auto&) { e.method = "cmkf"; });
  add("cmkf loss 30%", [](auto& e, auto& c) { e.method = "cmkf"; c.loss_probability = 0.3; });
  add("cmkf loss 60%", [](auto& e, auto& c) { e.method = "cmkf"; c.loss_probability = 0.6; });

  PaperSimStreamParams sp;
  sp.duration = duration;
  std::vector<std::vector<StreamStep>> streams;
  for (int s = 0; s < seeds; ++s) streams.push_back(MakePaperSimStream(sp, 1000 + s));
  std::printf("paper_sim stream: 4 pursuers at 7 m (2 m above), target circle 10 m at 3 m/s, dt %.2f s, "
              "sigma %.3f rad, %g s, error counted from t = 5 s; median over %d seeds\n\n",
              sp.dt, sp.bearing_sigma, duration, seeds);
  std::printf("| setting | position RMSE (m) | mean error (m) | velocity RMSE (m/s) |\n|---|---|---|---|\n");
  for (const Row& r : rows) {
    std::vector<double> rmse, mean, vel;
    for (int s = 0; s < seeds; ++s) {
      auto net = MakeEstimationNetwork(r.est, r.comms, sp.n_pursuers);
      std::mt19937_64 rng = netcatch::RngStreams(2000 + s).Stream("comms");
      const StreamErrors e = RunOnStream(*net, streams[s], 5.0, rng);
      rmse.push_back(e.finite && e.all_initialised ? e.position_rmse : 1e99);
      mean.push_back(e.finite && e.all_initialised ? e.position_mean : 1e99);
      vel.push_back(e.finite && e.all_initialised ? e.velocity_rmse : 1e99);
    }
    std::printf("| %s | %.3f | %.3f | %.3f |\n", r.label.c_str(), Median(rmse), Median(mean), Median(vel));
  }
  return 0;
}
