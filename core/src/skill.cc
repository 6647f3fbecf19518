// Skill of a yes/no decision; see skill.h.
#include "netcatch/core/skill.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <stdexcept>

#include "netcatch/core/output.h"
#include "netcatch/core/rng.h"

namespace netcatch {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double Ratio(double a, double b) { return b > 0 ? a / b : kNaN; }

nlohmann::json Ci(const Interval& i) { return nlohmann::json::array({JsonNumberOrNull(i.lo), JsonNumberOrNull(i.hi)}); }

// Percentile interval of the finite values (NaN replicates — e.g. a resample without positives
// for balanced accuracy — are left out; none left: NaN).
Interval Percentile(std::vector<double> v, double level) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return {kNaN, kNaN};
  std::sort(v.begin(), v.end());
  const double a = 0.5 * (1 - level);
  auto at = [&](double q) {
    const double pos = q * static_cast<double>(v.size() - 1);
    const std::size_t i = static_cast<std::size_t>(std::floor(pos));
    const std::size_t j = std::min(i + 1, v.size() - 1);
    return v[i] + (pos - static_cast<double>(i)) * (v[j] - v[i]);
  };
  return {at(a), at(1 - a)};
}

}  // namespace

Interval WilsonScore(int k, int n, double z) {
  if (n <= 0) return {0.0, 1.0};
  const double p = static_cast<double>(k) / n, z2 = z * z;
  const double den = 1 + z2 / n, centre = (p + z2 / (2.0 * n)) / den;
  const double half = z * std::sqrt(p * (1 - p) / n + z2 / (4.0 * n * n)) / den;
  // At k = 0 (k = n) the lower (upper) bound is exactly 0 (1): centre and half are equal there
  // algebraically, but rounding can leave 1e-17, and a floor "bound > 0" must see zero as zero.
  return {k <= 0 ? 0.0 : std::max(0.0, centre - half), k >= n ? 1.0 : std::min(1.0, centre + half)};
}

void SkillFigures(int tp, int fp, int fn, int tn, double& precision, double& recall, double& specificity, double& f1,
                  double& mcc, double& balanced_accuracy) {
  precision = Ratio(tp, tp + fp);
  recall = Ratio(tp, tp + fn);
  specificity = Ratio(tn, tn + fp);
  const int f1_den = 2 * tp + fp + fn;
  f1 = f1_den > 0 ? 2.0 * tp / f1_den : kNaN;
  const double d = static_cast<double>(tp + fp) * (tp + fn) * (tn + fp) * (tn + fn);
  mcc = d > 0 ? (static_cast<double>(tp) * tn - static_cast<double>(fp) * fn) / std::sqrt(d) : 0.0;
  balanced_accuracy = 0.5 * (recall + specificity);  // NaN when either is undefined
}

BinarySkill ScoreSkill(int tp, int fp, int fn, int tn, const SkillOptions& opt) {
  if (tp < 0 || fp < 0 || fn < 0 || tn < 0) throw std::invalid_argument("ScoreSkill: negative count");
  BinarySkill s;
  s.tp = tp;
  s.fp = fp;
  s.fn = fn;
  s.tn = tn;
  const int n = s.n();
  SkillFigures(tp, fp, fn, tn, s.precision, s.recall, s.specificity, s.f1, s.mcc, s.balanced_accuracy);
  s.accuracy = Ratio(tp + tn, n);
  s.base_rate = Ratio(tp + fn, n);
  s.fire_rate = Ratio(tp + fp, n);
  s.accuracy_ci = WilsonScore(tp + tn, n, opt.z);
  s.precision_ci = tp + fp > 0 ? WilsonScore(tp, tp + fp, opt.z) : Interval{kNaN, kNaN};
  s.recall_ci = tp + fn > 0 ? WilsonScore(tp, tp + fn, opt.z) : Interval{kNaN, kNaN};
  s.specificity_ci = tn + fp > 0 ? WilsonScore(tn, tn + fp, opt.z) : Interval{kNaN, kNaN};
  s.base_rate_ci = WilsonScore(tp + fn, n, opt.z);
  s.fire_rate_ci = WilsonScore(tp + fp, n, opt.z);
  if (opt.bootstrap <= 0 || n == 0) {
    s.f1_ci = s.mcc_ci = s.balanced_accuracy_ci = {kNaN, kNaN};
    return s;
  }
  // Bootstrap: n cases resampled with replacement = multinomial(n; cell shares), drawn as a
  // chain of binomials. The stream depends on the seed and the counts only.
  std::mt19937_64 rng = RngStreams(opt.seed ^ SplitMix64((static_cast<std::uint64_t>(tp) << 48) ^
                                                         (static_cast<std::uint64_t>(fp) << 32) ^
                                                         (static_cast<std::uint64_t>(fn) << 16) ^
                                                         static_cast<std::uint64_t>(tn)))
                            .Stream("skill.bootstrap");
  const double p_tp = double(tp) / n, p_fp = double(fp) / n, p_fn = double(fn) / n;
  std::vector<double> f1s, mccs, bas;
  f1s.reserve(opt.bootstrap);
  mccs.reserve(opt.bootstrap);
  bas.reserve(opt.bootstrap);
  for (int b = 0; b < opt.bootstrap; ++b) {
    int left = n;
    double mass = 1.0;
    auto draw = [&](double p) {
      if (left <= 0 || p <= 0) return 0;
      const double q = std::min(1.0, p / mass);
      mass -= p;
      const int k = q >= 1.0 ? left : std::binomial_distribution<int>(left, q)(rng);
      left -= k;
      return k;
    };
    const int btp = draw(p_tp), bfp = draw(p_fp), bfn = draw(p_fn), btn = left;
    double pr, rc, sp, f1, mcc, ba;
    SkillFigures(btp, bfp, bfn, btn, pr, rc, sp, f1, mcc, ba);
    f1s.push_back(f1);
    mccs.push_back(mcc);
    bas.push_back(ba);
  }
  s.f1_ci = Percentile(std::move(f1s), opt.level);
  s.mcc_ci = Percentile(std::move(mccs), opt.level);
  s.balanced_accuracy_ci = Percentile(std::move(bas), opt.level);
  return s;
}

BinarySkill ScoreSkill(const std::vector<bool>& truth, const std::vector<bool>& fire, const SkillOptions& opt) {
  if (truth.size() != fire.size()) throw std::invalid_argument("ScoreSkill: truth and decisions differ in length");
  int tp = 0, fp = 0, fn = 0, tn = 0;
  for (std::size_t i = 0; i < truth.size(); ++i) (fire[i] ? (truth[i] ? tp : fp) : (truth[i] ? fn : tn))++;
  return ScoreSkill(tp, fp, fn, tn, opt);
}

nlohmann::json BinarySkill::ToJson() const {
  return {{"n", n()},
          {"confusion", {{"fire_captured", tp}, {"fire_not_captured", fp}, {"hold_captured", fn}, {"hold_not_captured", tn}}},
          {"accuracy", JsonNumberOrNull(accuracy)},
          {"accuracy_ci", Ci(accuracy_ci)},
          {"precision", JsonNumberOrNull(precision)},
          {"precision_ci", Ci(precision_ci)},
          {"recall", JsonNumberOrNull(recall)},
          {"recall_ci", Ci(recall_ci)},
          {"specificity", JsonNumberOrNull(specificity)},
          {"specificity_ci", Ci(specificity_ci)},
          {"f1", JsonNumberOrNull(f1)},
          {"f1_ci", Ci(f1_ci)},
          {"mcc", JsonNumberOrNull(mcc)},
          {"mcc_ci", Ci(mcc_ci)},
          {"balanced_accuracy", JsonNumberOrNull(balanced_accuracy)},
          {"balanced_accuracy_ci", Ci(balanced_accuracy_ci)},
          {"base_rate", JsonNumberOrNull(base_rate)},
          {"base_rate_ci", Ci(base_rate_ci)},
          {"fire_rate", JsonNumberOrNull(fire_rate)},
          {"fire_rate_ci", Ci(fire_rate_ci)}};
}

NoSkillRules ScoreNoSkill(const std::vector<bool>& truth, const SkillOptions& opt) {
  const std::size_t n = truth.size();
  std::size_t positives = 0;
  for (bool t : truth) positives += t;
  const double base = n ? double(positives) / n : 0.0;
  std::mt19937_64 rng = RngStreams(opt.seed).Stream("skill.random-rule");
  std::bernoulli_distribution coin(base);
  std::vector<bool> random(n);
  for (std::size_t i = 0; i < n; ++i) random[i] = coin(rng);
  NoSkillRules r;
  r.never = ScoreSkill(truth, std::vector<bool>(n, false), opt);
  r.always = ScoreSkill(truth, std::vector<bool>(n, true), opt);
  r.random = ScoreSkill(truth, random, opt);
  return r;
}

nlohmann::json NoSkillRules::ToJson() const {
  return {{"never", never.ToJson()}, {"always", always.ToJson()}, {"random", random.ToJson()}};
}

std::vector<std::string> SkillShortfalls(const BinarySkill& k, const SkillRequirement& r) {
  std::vector<std::string> out;
  char buf[200];
  if (!std::isfinite(k.recall)) {
    // (emplace_back, not push_back of a temporary: GCC 12 at -O2+ reports libstdc++'s false
    // -Warray-bounds in the temporary's move when std::string comes from a precompiled header.)
    out.emplace_back("recall undefined (no capturable case in the draw)");
  } else if (!(k.recall_ci.lo > r.recall_lo)) {
    std::snprintf(buf, sizeof buf, "recall %.3f: lower 95 %% bound %.3f not above %.3f", k.recall, k.recall_ci.lo,
                  r.recall_lo);
    out.push_back(buf);
  }
  if (!(k.mcc_ci.lo > r.mcc_lo)) {
    std::snprintf(buf, sizeof buf, "MCC %.3f: lower 95 %% bound %.3f not above %.3f", k.mcc, k.mcc_ci.lo, r.mcc_lo);
    out.push_back(buf);
  }
  return out;
}

}  // namespace netcatch
