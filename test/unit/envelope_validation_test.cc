// Validation of the envelope (issues 3 and 10): a reduced, seeded draw of target states relative
// to the shooter, each shot with the full net + contact verdict (the truth), and the envelope's
// decisions through the shipped table, judged by skill (recall, Matthews correlation with 95 %
// intervals) against the no-skill rules; see TofHasSkillTheNoSkillRulesLack.
// NETCATCH_VALIDATION_DRAWS overrides the number of draws (the `long` ctest runs 500).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "netcatch/core/config.h"
#include "netcatch/net/envelope_validation.h"

namespace netcatch {
namespace {

// Issue 10, deliverable 6: the envelope the pursuers fire on (`tof`, the table's capture
// fraction) has skill, judged by a requirement that the no-skill rules demonstrably fail.
//
// Domain: the boundary draw (most draws near the decision boundary: a third captured, a third
// grazed, a third missed) on the span where the time-of-flight test decides, crossing times in
// [t_open, t_close] (boundary_time_min = boundary_time_max = 1). Crossings after t_close, where
// the closed net still bags a target near its centre, are outside what this test of the corner
// quadrilateral can see; `netcatch envelope validate` reports them (issue-10 notes).
//
// The requirement (core/skill.h SkillShortfalls): recall's lower 95 % bound above 0.4 (95 %
// sure it finds more than 40 % of the capturable targets) and the Matthews correlation's above
// 0.3 (95 % sure of a real, moderate correlation with the truth). The same function is applied to
// never-fire (recall 0), always-fire (MCC 0) and fire-at-random-with-the-base-rate on the same
// draws, and must report a shortfall for each: the assertion that passes the envelope is one that
// no rule without skill passes. It replaces the accuracy check (accuracy >= 0.95 on the uniform
// box) that a never-fire rule passed in most seeds.
//
// Out of sample: the capture fraction was calibrated on seed 1's box draw; this is seed 2 (the
// `long` ctest: NETCATCH_VALIDATION_DRAWS draws, seed 3). 100 draws: ~30 s of CPU.
TEST(EnvelopeValidation, TofHasSkillTheNoSkillRulesLack) {
  ValidationConfig cfg = LoadConfig<ValidationConfig>(DataDir() + "/scenarios/envelope_validate.yaml", {});
  const char* env = std::getenv("NETCATCH_VALIDATION_DRAWS");
  cfg.validation.draws = env ? std::atoi(env) : 100;
  cfg.seed = env ? 3 : 2;
  cfg.validation.twin = false;  // the truth's floor is measured by `netcatch envelope validate`
  cfg.validation.distribution = "boundary";
  cfg.validation.boundary_time_min = 1.0;
  cfg.validation.boundary_time_max = 1.0;
  EnvelopeBuildConfig built = LoadConfig<EnvelopeBuildConfig>(DataDir() + "/scenarios/envelope_default.yaml", {});
  const EnvelopeTable shipped = EnvelopeTable::Load(ResolveDataPath(cfg.validation.table), &built);
  // The shipped grid rebuilt with the rim and the sheet (45 shots, ~1.5 s): the same hash and
  // corner data, hence the same draws and tof decisions as the shipped table; the rim and sheet
  // tests at the true state's margin, 0.05 m (issue-10 notes).
  built.table.rim_angles = 16;
  built.table.rim_margin = 0.05;
  const EnvelopeTable table = EnvelopeTable::Build(built);
  ASSERT_EQ(table.hash(), shipped.hash());
  ASSERT_TRUE(table.has_sheet());
  const ValidationResult r = ValidateEnvelope(cfg, table);
  ASSERT_EQ(static_cast<int>(r.draws.size()), cfg.validation.draws);
  EXPECT_EQ(r.failed, 0);
  const SkillRequirement req{0.4, 0.3};
  // The summary's skill_check uses the same floors by default.
  EXPECT_EQ(r.requirement.recall_lo, req.recall_lo);
  EXPECT_EQ(r.requirement.mcc_lo, req.mcc_lo);
  auto show = [](const std::string& name, const BinarySkill& k) {
    std::cout << "[ validation ] " << name << ": tp " << k.tp << " fp " << k.fp << " fn " << k.fn << " tn " << k.tn
              << ", precision " << k.precision << " recall " << k.recall << " [" << k.recall_ci.lo << ", "
              << k.recall_ci.hi << "] MCC " << k.mcc << " [" << k.mcc_ci.lo << ", " << k.mcc_ci.hi << "]\n";
  };
  const VariantScore* tof = nullptr;
  const VariantScore* stat = nullptr;
  const VariantScore* rim = nullptr;
  const VariantScore* sheet = nullptr;
  for (const auto& v : r.variants) {
    if (v.name == "tof") tof = &v;
    if (v.name == "static") stat = &v;
    if (v.name == "rim") rim = &v;
    if (v.name == "sheet") sheet = &v;
    show(v.name, v.skill);
  }
  ASSERT_TRUE(tof && stat && rim && sheet);
  // A draw that can tell skill from none: both verdicts well represented.
  EXPECT_GE(tof->tp + tof->fn, 20) << "captures";
  EXPECT_GE(tof->fp + tof->tn, 20) << "non-captures";
  const auto shortfalls = SkillShortfalls(tof->skill, req);
  for (const auto& s : shortfalls) ADD_FAILURE() << "tof: " << s;
  for (const auto& s : SkillShortfalls(sheet->skill, req)) ADD_FAILURE() << "sheet: " << s;
  // The sheet test (envelope_table.h) is the rim test plus the cloth the recoiled edge no longer
  // outlines: it finds at least the rim's captures on the same draws. On the drag-free net (the
  // default until 2026-12-25) the edge recoils inside the working range and the sheet found more
  // (the long run, 500 draws, seed 3: MCC 0.815 [0.76, 0.86], rim 0.72 [0.66, 0.78], tof 0.67).
  // The default net in air keeps its mouth open over 4-8 m (issue 9 D2) and on this draw the two
  // decide alike (measured 2026-12-25: recall 0.901, MCC 0.688 both), so only "at least" holds for
  // it; the sheet's gain where the rim has recoiled is EnvelopeTable.SheetReachesWhereTheRecoiledRimDoesNot's
  // (on the drag-free net).
  EXPECT_GE(sheet->skill.recall, rim->skill.recall);
  EXPECT_GE(sheet->skill.mcc, rim->skill.mcc);
  // The same assertion fails for every rule without skill, on the same draws.
  for (const auto& [name, k] : {std::pair<const char*, const BinarySkill*>{"never", &r.no_skill.never},
                                {"always", &r.no_skill.always},
                                {"random", &r.no_skill.random}}) {
    show(std::string("no-skill ") + name, *k);
    const auto sf = SkillShortfalls(*k, req);
    EXPECT_FALSE(sf.empty()) << "the no-skill rule '" << name << "' passes the requirement: it says nothing";
    for (const auto& s : sf) std::cout << "[ validation ]   " << name << " fails as it must: " << s << "\n";
  }
  // The finding of issue 3: the paper's static test over-fires for this net (its capture region
  // is the net's bunched centre, far smaller than the corner hull); it has less skill than tof.
  EXPECT_LT(stat->skill.mcc, tof->skill.mcc);
  EXPECT_FALSE(SkillShortfalls(stat->skill, req).empty()) << "the static test over-fires: MCC bound below the floor";
  // summary.json: today's keys, and the skill check naming the same verdicts.
  const auto s = r.Summary();
  for (const char* k : {"n", "accuracy", "false_fire_rate", "missed_opportunity_rate", "confusion"})
    EXPECT_TRUE(s["variants"]["tof"].contains(k)) << k;
  EXPECT_EQ(s["skill_check"]["variants"]["tof"].size(), shortfalls.size());
  for (const char* k : {"never", "always", "random"}) EXPECT_FALSE(s["skill_check"]["no_skill"][k].empty()) << k;
  EXPECT_EQ(s["distribution"]["name"], "boundary");
}

TEST(EnvelopeValidation, SameSeedSameDraw) {
  ValidationConfig cfg = LoadConfig<ValidationConfig>(DataDir() + "/scenarios/envelope_validate.yaml", {});
  cfg.validation.draws = 12;
  cfg.validation.twin = false;
  const EnvelopeTable table = EnvelopeTable::Load(ResolveDataPath(cfg.validation.table));
  cfg.validation.jobs = 1;
  const ValidationResult a = ValidateEnvelope(cfg, table);
  cfg.validation.jobs = 2;
  const ValidationResult b = ValidateEnvelope(cfg, table);
  for (int i = 0; i < 12; ++i) {
    EXPECT_EQ(a.draws[i].p_S, b.draws[i].p_S);
    EXPECT_EQ(a.draws[i].truth, b.draws[i].truth);
    EXPECT_EQ(a.draws[i].first_contact_time, b.draws[i].first_contact_time);
    EXPECT_EQ(a.draws[i].tof, b.draws[i].tof);
  }
}

// Piece A of issue 10: the boundary draw puts the target where the drawn crossing says. The
// envelope's time-of-flight test (plane bisection, another code path) must find the net's plane
// passing the target at the drawn crossing time, and with the corner quad itself (fraction 1)
// fire for every offset well inside it (rho < 0.6 of the corner radius: a square's inscribed
// circle is 0.707 of it) and hold for every offset well outside (rho > 1.1).
TEST(EnvelopeValidation, BoundaryDrawCrossesTheNetWhereDrawn) {
  const EnvelopeTable table = EnvelopeTable::Load(ResolveDataPath(ValidationParams{}.table));
  ValidationParams vp;
  vp.distribution = "boundary";
  vp.draws = 400;
  vp.boundary_radius_max = 1.5;
  const auto draws = DrawValidationStates(vp, table, 7);
  ASSERT_EQ(static_cast<int>(draws.size()), 400);
  int checked_in = 0, checked_out = 0, timed = 0;
  double lo_r = 1e9, hi_r = -1e9;
  for (const auto& d : draws) {
    ASSERT_TRUE(std::isfinite(d.cross_time) && std::isfinite(d.cross_radius));
    lo_r = std::min(lo_r, d.cross_radius);
    hi_r = std::max(hi_r, d.cross_radius);
    const auto [t_open, t_close] = table.OpenCloseAt(d.conditions);
    EXPECT_GE(d.cross_time, vp.boundary_time_min * t_open - 1e-12);
    EXPECT_LE(d.cross_time, std::min(vp.boundary_time_max * t_close, vp.window) + 1e-12);
    EXPECT_LE(d.v_S.norm(), vp.max_speed + 1e-12);
    // Well inside the envelope's open span (the test is defined there only).
    if (d.cross_time < t_open + 0.02 || d.cross_time > t_close - 0.02) continue;
    const double t = table.CaptureTimeOfFlight(d.conditions, d.p_S, d.v_S, 1.0);
    if (d.cross_radius < 0.6) {
      ++checked_in;
      EXPECT_GE(t, 0) << "rho " << d.cross_radius << " t_c " << d.cross_time;
      if (t >= 0) {
        ++timed;
        EXPECT_NEAR(t, d.cross_time, 0.011) << "rho " << d.cross_radius;  // one table sample
      }
    } else if (d.cross_radius > 1.1) {
      ++checked_out;
      EXPECT_LT(t, 0) << "rho " << d.cross_radius << " t_c " << d.cross_time;
    }
  }
  EXPECT_GT(checked_in, 40);
  EXPECT_GT(checked_out, 40);
  EXPECT_GT(timed, 40);
  EXPECT_LT(lo_r, 0.05);
  EXPECT_GT(hi_r, 1.45);
}

// CrossingAfterOpen on a track with a known answer: a 2 m square (corners at y, z = +-1) flying
// along x_S at 10 m/s; a hovering target at x = 5 is crossed at t = 0.5 with the gauge of a
// square, max(|y|, |z|).
TEST(EnvelopeValidation, CrossingAfterOpenOnASquare) {
  CornerTrack tr;
  for (int k = 0; k <= 100; ++k) {
    const double t = 0.01 * k, x = 10 * t;
    tr.t.push_back(t);
    tr.c.push_back({Eigen::Vector3d(x, 1, 1), Eigen::Vector3d(x, -1, 1), Eigen::Vector3d(x, -1, -1),
                    Eigen::Vector3d(x, 1, -1)});
  }
  const Eigen::Vector3d still = Eigen::Vector3d::Zero();
  for (const auto& [y, z] : {std::pair{0.3, 0.0}, {0.5, 0.5}, {0.3, -0.6}, {-1.5, 0.2}, {0.0, 0.0}}) {
    const NetCrossing x = CrossingAfterOpen(tr, Eigen::Vector3d(5.0, y, z), still, 0.0, 1.0);
    EXPECT_NEAR(x.time, 0.5, 1e-12);
    EXPECT_NEAR(x.gauge, std::max(std::abs(y), std::abs(z)), 1e-12) << y << " " << z;
  }
  // A target moving away at 4 m/s from x = 3: 10 t = 3 + 4 t, t = 0.5.
  const NetCrossing m = CrossingAfterOpen(tr, Eigen::Vector3d(3, 0.2, 0), Eigen::Vector3d(4, 0, 0), 0.0, 1.0);
  EXPECT_NEAR(m.time, 0.5, 1e-12);
  EXPECT_NEAR(m.gauge, 0.2, 1e-12);
  // Behind the net at the start, out of reach within the span: no crossing.
  EXPECT_LT(CrossingAfterOpen(tr, Eigen::Vector3d(-1, 0, 0), still, 0.0, 1.0).time, 0);
  EXPECT_LT(CrossingAfterOpen(tr, Eigen::Vector3d(5, 0, 0), still, 0.0, 0.4).time, 0);
  EXPECT_LT(CrossingAfterOpen(tr, Eigen::Vector3d(5, 0, 0), still, 0.6, 1.0).time, 0);
}

// On the shipped table, inside the open span, CrossingAfterOpen (corners interpolated, then the
// plane) agrees with the table's time-of-flight test (plane distances interpolated): the same
// crossing time to a sample, and gauge <= 1 where the full-quad test fires.
TEST(EnvelopeValidation, CrossingAfterOpenAgreesWithTheTableInTheOpenSpan) {
  const EnvelopeTable table = EnvelopeTable::Load(ResolveDataPath(ValidationParams{}.table));
  ValidationParams vp;
  vp.distribution = "boundary";
  vp.draws = 400;
  vp.boundary_radius_max = 1.5;
  vp.boundary_time_min = vp.boundary_time_max = 1.0;
  int n = 0, same = 0;
  for (const auto& d : DrawValidationStates(vp, table, 11)) {
    const auto [t_open, t_close] = table.OpenCloseAt(d.conditions);
    if (d.cross_time < t_open + 0.02 || d.cross_time > t_close - 0.02) continue;
    const NetCrossing x = CrossingAfterOpen(table.TrackAt(d.conditions), d.p_S, d.v_S, t_open, 1.0);
    ASSERT_GE(x.time, 0);
    EXPECT_NEAR(x.time, d.cross_time, 0.011);
    const double t = table.CaptureTimeOfFlight(d.conditions, d.p_S, d.v_S, 1.0);
    if (t >= 0) {
      EXPECT_NEAR(x.time, t, 0.011);
    }
    ++n;
    same += (t >= 0) == (x.gauge <= 1.0);
  }
  EXPECT_GT(n, 200);
  EXPECT_GE(same, 0.97 * n) << same << " of " << n;
}

TEST(EnvelopeValidation, DistributionsHaveTheirOwnStreams) {
  const EnvelopeTable table = EnvelopeTable::Load(ResolveDataPath(ValidationParams{}.table));
  ValidationParams vp;
  vp.draws = 20;
  const auto box = DrawValidationStates(vp, table, 3);
  vp.distribution = "boundary";
  const auto b1 = DrawValidationStates(vp, table, 3);
  const auto b2 = DrawValidationStates(vp, table, 3);
  const auto b3 = DrawValidationStates(vp, table, 4);
  for (int i = 0; i < 20; ++i) {
    EXPECT_EQ(b1[i].p_S, b2[i].p_S);
    EXPECT_NE(b1[i].p_S, b3[i].p_S);
    EXPECT_NE(b1[i].p_S, box[i].p_S);
    EXPECT_TRUE(std::isnan(box[i].cross_time));
    // The box draws stay in their box.
    for (int k = 0; k < 3; ++k) {
      EXPECT_GE(box[i].p_S[k], vp.box_min[k]);
      EXPECT_LE(box[i].p_S[k], vp.box_max[k]);
    }
  }
  vp.distribution = "grid";
  EXPECT_THROW(DrawValidationStates(vp, table, 3), ConfigError);
}

TEST(EnvelopeValidation, UnknownDistributionNamesTheKey) {
  try {
    LoadConfig<ValidationConfig>(DataDir() + "/scenarios/envelope_validate.yaml", {"validation.distribution=grid"});
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("validation.distribution"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("grid"), std::string::npos) << e.what();
  }
  try {
    LoadConfig<ValidationConfig>(DataDir() + "/scenarios/envelope_validate.yaml",
                                 {"validation.distribution=boundary", "validation.boundary_radius_max=0"});
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("validation.boundary_radius_max"), std::string::npos) << e.what();
  }
}

TEST(EnvelopeValidation, TwinShotChangesOnlySpeedAndStep) {
  ShootConfig s;
  s.solver.method = "explicit";
  ShotResult first;
  first.net.stats.fixed_step = 8e-5;
  ValidationParams vp;
  const ShootConfig t = TwinShot(s, first, vp);
  EXPECT_DOUBLE_EQ(t.launch.speed, s.launch.speed * (1 + 1e-6));
  EXPECT_FALSE(t.solver.fixed_step.is_auto);
  EXPECT_DOUBLE_EQ(t.solver.fixed_step.value, 4e-5);
  EXPECT_DOUBLE_EQ(t.contact.step_fraction, 0.5 * s.contact.step_fraction);
  EXPECT_EQ(t.launch.corner_speed, s.launch.corner_speed);
  EXPECT_EQ(ToYaml(t.net), ToYaml(s.net));
  ShootConfig c = s;
  c.solver.method = "adams";
  const ShootConfig tc = TwinShot(c, first, vp);
  EXPECT_DOUBLE_EQ(tc.solver.rtol, 0.5 * c.solver.rtol);
  EXPECT_TRUE(tc.solver.fixed_step.is_auto);
}

TEST(EnvelopeValidation, SummaryCarriesSkillNoSkillRulesAndTheTruthFloor) {
  // A handful of draws with twins: the keys and the bookkeeping (the figures themselves are
  // the skill tests' business).
  ValidationConfig cfg = LoadConfig<ValidationConfig>(DataDir() + "/scenarios/envelope_validate.yaml", {});
  cfg.validation.draws = 6;
  cfg.validation.bootstrap = 200;
  const EnvelopeTable table = EnvelopeTable::Load(ResolveDataPath(cfg.validation.table));
  const ValidationResult r = ValidateEnvelope(cfg, table);
  EXPECT_EQ(r.floor.n, 6);
  int agree = 0;
  for (const auto& d : r.draws) {
    EXPECT_TRUE(d.has_twin);
    agree += d.captured() == d.twin_captured();
  }
  EXPECT_EQ(r.floor.agree, agree);
  const auto s = r.Summary();
  for (const char* k : {"precision", "recall", "f1", "mcc", "balanced_accuracy", "mcc_ci", "precision_ci"})
    EXPECT_TRUE(s["variants"]["tof"]["skill"].contains(k)) << k;
  for (const char* k : {"never", "always", "random"}) EXPECT_TRUE(s["no_skill"].contains(k)) << k;
  EXPECT_EQ(s["no_skill"]["always"]["fire_rate"].get<double>(), 1.0);
  EXPECT_EQ(s["no_skill"]["never"]["fire_rate"].get<double>(), 0.0);
  EXPECT_TRUE(s["truth_floor"].contains("agreement"));
  EXPECT_TRUE(s["truth_floor"]["judged"]["tof"].contains("precision_goal"));
  // Today's keys stay.
  for (const char* k : {"n", "accuracy", "false_fire_rate", "missed_opportunity_rate", "confusion"})
    EXPECT_TRUE(s["variants"]["tof"].contains(k)) << k;
}

}  // namespace
}  // namespace netcatch
