// Skill metrics (core/skill.h) against figures computed by hand, interval coverage, and the
// no-skill rules.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "netcatch/core/rng.h"
#include "netcatch/core/skill.h"

namespace netcatch {
namespace {

TEST(Skill, FiguresOfAConfusionMatrixByHand) {
  // tp 30, fp 10, fn 20, tn 140 (n 200).
  const BinarySkill s = ScoreSkill(30, 10, 20, 140);
  EXPECT_EQ(s.n(), 200);
  EXPECT_DOUBLE_EQ(s.precision, 0.75);
  EXPECT_DOUBLE_EQ(s.recall, 0.6);
  EXPECT_DOUBLE_EQ(s.specificity, 140.0 / 150.0);
  EXPECT_DOUBLE_EQ(s.accuracy, 0.85);
  EXPECT_DOUBLE_EQ(s.f1, 60.0 / 90.0);
  // (30*140 - 10*20) / sqrt(40 * 50 * 150 * 160) = 4000 / sqrt(48e6)
  EXPECT_NEAR(s.mcc, 4000.0 / std::sqrt(48e6), 1e-15);
  EXPECT_DOUBLE_EQ(s.balanced_accuracy, 0.5 * (0.6 + 140.0 / 150.0));
  EXPECT_DOUBLE_EQ(s.base_rate, 0.25);
  EXPECT_DOUBLE_EQ(s.fire_rate, 0.2);
}

TEST(Skill, WilsonIntervalMatchesTheClosedForm) {
  // k = 8 of n = 10 at z = 1.96: centre (0.8 + 1.9208/10) / 1.38416, half-width by the formula.
  const double z = 1.959963984540054, n = 10, p = 0.8;
  const double den = 1 + z * z / n, c = (p + z * z / (2 * n)) / den;
  const double h = z * std::sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den;
  const Interval w = WilsonScore(8, 10);
  EXPECT_NEAR(w.lo, c - h, 1e-15);
  EXPECT_NEAR(w.hi, c + h, 1e-15);
  EXPECT_NEAR(w.lo, 0.4902, 1e-4);  // tabulated (Brown, Cai & DasGupta 2001 style)
  EXPECT_NEAR(w.hi, 0.9433, 1e-4);
  // The paper's 11 of 17 (independent Python evaluation of the formula; the batch's interval).
  EXPECT_NEAR(WilsonScore(11, 17).lo, 0.41300, 1e-5);
  EXPECT_NEAR(WilsonScore(11, 17).hi, 0.82690, 1e-5);
  EXPECT_NEAR(WilsonScore(0, 10, 1.96).hi, 0.2775, 5e-4);
  // 0 of n: lower bound 0; n of n: upper bound 1.
  EXPECT_EQ(WilsonScore(0, 20).lo, 0.0);
  EXPECT_EQ(WilsonScore(20, 20).hi, 1.0);
  // Exactly, for every n (rounding once left 1e-17 at n = 100, and a never-fire rule's recall
  // bound then passed a floor "> 0").
  for (int m = 1; m <= 5000; m += 7) {
    EXPECT_EQ(WilsonScore(0, m).lo, 0.0) << m;
    EXPECT_EQ(WilsonScore(m, m).hi, 1.0) << m;
  }
}

TEST(Skill, UndefinedFiguresFollowTheConventions) {
  const BinarySkill never = ScoreSkill(0, 0, 5, 95);
  EXPECT_TRUE(std::isnan(never.precision));
  EXPECT_EQ(never.recall, 0.0);
  EXPECT_EQ(never.mcc, 0.0);
  EXPECT_EQ(never.f1, 0.0);
  const auto j = never.ToJson();
  EXPECT_TRUE(j["precision"].is_null());
  EXPECT_EQ(j["confusion"]["hold_captured"], 5);
  const BinarySkill always = ScoreSkill(5, 95, 0, 0);
  EXPECT_EQ(always.recall, 1.0);
  EXPECT_EQ(always.mcc, 0.0);
  EXPECT_DOUBLE_EQ(always.precision, 0.05);
  EXPECT_EQ(always.specificity, 0.0);
  EXPECT_TRUE(std::isnan(ScoreSkill(0, 0, 3, 0).specificity));  // no negatives at all
}

TEST(Skill, BootstrapIntervalsContainTheFigureShrinkWithNAndAreSeeded) {
  const BinarySkill a = ScoreSkill(30, 10, 20, 140);
  EXPECT_LT(a.mcc_ci.lo, a.mcc);
  EXPECT_GT(a.mcc_ci.hi, a.mcc);
  EXPECT_LT(a.f1_ci.lo, a.f1);
  EXPECT_GT(a.f1_ci.hi, a.f1);
  EXPECT_LT(a.balanced_accuracy_ci.lo, a.balanced_accuracy);
  EXPECT_GT(a.balanced_accuracy_ci.hi, a.balanced_accuracy);
  const BinarySkill big = ScoreSkill(300, 100, 200, 1400);  // same shares, 10x the cases
  EXPECT_LT(big.mcc_ci.hi - big.mcc_ci.lo, 0.5 * (a.mcc_ci.hi - a.mcc_ci.lo));  // ~1/sqrt(10)
  const BinarySkill again = ScoreSkill(30, 10, 20, 140);
  EXPECT_EQ(again.mcc_ci.lo, a.mcc_ci.lo);
  EXPECT_EQ(again.mcc_ci.hi, a.mcc_ci.hi);
  SkillOptions other;
  other.seed = 2;
  EXPECT_NE(ScoreSkill(30, 10, 20, 140, other).mcc_ci.lo, a.mcc_ci.lo);
}

TEST(Skill, BootstrapIntervalCoversTheTrueMccAboutNinetyFivePercent) {
  // Cases drawn from a known joint distribution (truth 20 %, recall 0.7, specificity 0.9);
  // the true MCC of that distribution is computed from the cell probabilities. Over 300
  // independent samples of 400 cases, the 95 % interval must cover it 90-99 % of the time.
  const double pt = 0.2, rc = 0.7, sp = 0.9;
  const double ptp = pt * rc, pfn = pt * (1 - rc), ptn = (1 - pt) * sp, pfp = (1 - pt) * (1 - sp);
  const double mcc_true =
      (ptp * ptn - pfp * pfn) / std::sqrt((ptp + pfp) * (ptp + pfn) * (ptn + pfp) * (ptn + pfn));
  std::mt19937_64 rng = RngStreams(5).Stream("coverage");
  std::uniform_real_distribution<double> u(0, 1);
  int covered = 0;
  const int reps = 300;
  SkillOptions opt;
  opt.bootstrap = 500;
  for (int r = 0; r < reps; ++r) {
    int tp = 0, fp = 0, fn = 0, tn = 0;
    for (int i = 0; i < 400; ++i) {
      const double x = u(rng);
      (x < ptp ? tp : x < ptp + pfp ? fp : x < ptp + pfp + pfn ? fn : tn)++;
    }
    opt.seed = 100 + r;
    const BinarySkill s = ScoreSkill(tp, fp, fn, tn, opt);
    covered += s.mcc_ci.lo <= mcc_true && mcc_true <= s.mcc_ci.hi;
  }
  EXPECT_GE(covered, 0.90 * reps);
  EXPECT_LE(covered, 0.99 * reps);
}

TEST(Skill, NoSkillRulesScoreNoSkill) {
  std::vector<bool> truth(4000, false);
  for (std::size_t i = 0; i < truth.size(); i += 10) truth[i] = true;  // base rate 0.1
  const NoSkillRules r = ScoreNoSkill(truth);
  EXPECT_EQ(r.never.tp + r.never.fp, 0);
  EXPECT_EQ(r.never.mcc, 0.0);
  EXPECT_EQ(r.always.recall, 1.0);
  EXPECT_EQ(r.always.mcc, 0.0);
  EXPECT_NEAR(r.always.precision, 0.1, 1e-12);
  // Random at the base rate: fires ~10 %, precision and recall ~ the base rate, MCC ~ 0.
  EXPECT_NEAR(r.random.fire_rate, 0.1, 0.015);
  EXPECT_NEAR(r.random.precision, 0.1, 0.05);
  EXPECT_NEAR(r.random.recall, 0.1, 0.05);
  // |MCC| of an independent rule ~ 1/sqrt(n) = 0.016: within 4 sigma. (Interval coverage is
  // the coverage test's business: one seed's 95 % interval may exclude 0.)
  EXPECT_LT(std::fabs(r.random.mcc), 0.064);
  EXPECT_LT(r.random.mcc_ci.hi - r.random.mcc_ci.lo, 0.1);
  // Seeded: the same truths give the same random rule.
  EXPECT_EQ(ScoreNoSkill(truth).random.tp, r.random.tp);
  const auto j = r.ToJson();
  EXPECT_TRUE(j.contains("never") && j.contains("always") && j.contains("random"));
}

TEST(Skill, RequirementJudgesLowerBoundsAndFailsEveryNoSkillRule) {
  // A decision with skill: tp 80, fp 10, fn 20, tn 290 (recall 0.8, MCC ~0.80).
  const BinarySkill good = ScoreSkill(80, 10, 20, 290);
  const SkillRequirement req{0.6, 0.6};
  EXPECT_TRUE(SkillShortfalls(good, req).empty());
  // The floor is on the lower bound, not the point: a floor between them fails.
  EXPECT_GT(good.recall, 0.75);
  EXPECT_LT(good.recall_ci.lo, 0.75);
  const auto r1 = SkillShortfalls(good, {0.75, 0.0});
  ASSERT_EQ(r1.size(), 1u);
  EXPECT_NE(r1[0].find("recall"), std::string::npos);
  const auto r2 = SkillShortfalls(good, {0.0, good.mcc_ci.lo});  // strictly above
  ASSERT_EQ(r2.size(), 1u);
  EXPECT_NE(r2[0].find("MCC"), std::string::npos);
  // The same counts on a smaller draw (a tenth): same point figures, wider bounds -> fails.
  EXPECT_FALSE(SkillShortfalls(ScoreSkill(8, 1, 2, 29), req).empty());
  // The no-skill rules on the same truths fail the same requirement.
  std::vector<bool> truth(400, false);
  for (int i = 0; i < 100; ++i) truth[i * 4] = true;
  const NoSkillRules ns = ScoreNoSkill(truth);
  EXPECT_FALSE(SkillShortfalls(ns.never, req).empty());
  EXPECT_FALSE(SkillShortfalls(ns.always, req).empty());
  EXPECT_FALSE(SkillShortfalls(ns.random, req).empty());
  // Even a weak requirement: never has no recall, always no correlation.
  EXPECT_FALSE(SkillShortfalls(ns.never, {0.0, -1.0}).empty());
  EXPECT_FALSE(SkillShortfalls(ns.always, {0.0, 0.0}).empty());
  // No positives: recall undefined, a failure.
  EXPECT_FALSE(SkillShortfalls(ScoreSkill(0, 3, 0, 97), {0.0, -1.0}).empty());
}

}  // namespace
}  // namespace netcatch
