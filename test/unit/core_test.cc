// core: the config schema (defaults, round trip, overrides, errors), RNG streams, NPZ writer.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "netcatch/core/output.h"
#include "netcatch/core/rng.h"
#include "netcatch/net/envelope_validation.h"
#include "netcatch/net/fixed_step.h"
#include "netcatch/net/shot_cost.h"
#include "test_util.h"
#include "scratch.h"

namespace netcatch {
namespace {

TEST(ConfigSchema, DragFreeNetFileEqualsInClassDefaults) {
  // data/nets/drag_free.yaml documents the in-class parameter set (the default net until
  // 2026-12-25); it must not drift from the code.
  const NetShotConfig c = ReadConfig<NetShotConfig>(LoadYamlWithIncludes(DataDir() + "/nets/drag_free.yaml"));
  EXPECT_TRUE(DiffFromDefaults(c).empty());
  const NetShotConfig d = ReadConfig<NetShotConfig>(LoadYamlWithIncludes(DataDir() + "/scenarios/net_drag_free.yaml"));
  EXPECT_TRUE(DiffFromDefaults(d).empty()) << "the drag-free scenario should be the in-class defaults";
  // The default net (data/nets/default.yaml, issue 9 D2) is the drag-free set in air with 250 g
  // weights and nylon damping as the split stage, nothing else; its scenario adds spread 20 deg.
  const NetShotConfig p = ReadConfig<NetShotConfig>(LoadYamlWithIncludes(DataDir() + "/nets/default.yaml"));
  NetShotConfig q;
  q.net.drag_model = "air";
  q.net.drag_coefficient = 1.0;
  q.net.corner_mass = 0.25;
  q.net.corner_radius = 0.0197;
  q.net.damping_ratio = 0.025;
  q.net.first_natural_frequency = AutoDouble::Of(80);
  q.solver.damping = "split";
  EXPECT_EQ(ToYaml(p), ToYaml(q));
  const NetShotConfig s = ReadConfig<NetShotConfig>(LoadYamlWithIncludes(DataDir() + "/scenarios/net_default.yaml"));
  q.launch.spread_angle_deg = 20;
  EXPECT_EQ(ToYaml(s), ToYaml(q)) << "the default scenario: the default net at spread 20 deg";
}

TEST(ConfigSchema, ResolvedYamlRoundTrips) {
  const NetShotConfig c = test::Config({"net.nodes_per_side=11", "launch.direction=[1, 0.5, 0.25]",
                                        "solver.atol_velocity=1e-5", "net.first_natural_frequency=1234.5",
                                        "seed=42", "solver.rtol=3.3e-7"});
  const NetShotConfig back = ReadConfig<NetShotConfig>(YAML::Load(ToYaml(c)));
  EXPECT_EQ(ToYaml(back), ToYaml(c));
  const auto diff = DiffFromDefaults(back);
  EXPECT_EQ(diff.size(), 6u);
  EXPECT_EQ(back.net.nodes_per_side, 11);
  EXPECT_EQ(back.solver.rtol, 3.3e-7);
  EXPECT_FALSE(back.net.first_natural_frequency.is_auto);
  EXPECT_EQ(back.seed, 42u);
}

void ExpectError(const std::vector<std::string>& sets, const std::string& key, const std::string& fragment) {
  try {
    test::Config(sets);
    ADD_FAILURE() << "no error for " << sets.front();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), key) << e.what();
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

TEST(ConfigSchema, ErrorsNameKeyValueAndExpectation) {
  ExpectError({"net.thread_radius=-0.001"}, "net.thread_radius", "-0.001 must be > 0 (m)");
  ExpectError({"net.nodes_per_side=1"}, "net.nodes_per_side", ">= 2");
  ExpectError({"net.nodes_per_side=2.5"}, "net.nodes_per_side", "integer");
  ExpectError({"net.bogus=1"}, "net.bogus", "not a known key");
  ExpectError({"bogus=1"}, "bogus", "not a known key");
  ExpectError({"launch.direction=[0, 0, 0]"}, "launch.direction", "zero vector");
  ExpectError({"launch.direction=[1, 0]"}, "launch.direction", "3 numbers");
  ExpectError({"solver.rtol=tight"}, "solver.rtol", "must be a number");
  ExpectError({"solver.method=rk45"}, "solver.method", "bdf-klu");
  ExpectError({"net=3"}, "net", "map");
  ExpectError({"net.thread_radius.x=1"}, "net.thread_radius", "must be a number");
  ExpectError({"duration=-1"}, "duration", "> 0");
  ExpectError({"output.nodes=maybe"}, "output.nodes", "true or false");
  ExpectError({"solver.method=bullet", "net.drag_coefficient=0.1"}, "net.drag_model", "Bullet");
}

// Field::AtMost (issue 13): an upper bound on top of the lower one, its reason in the message; the
// bound itself is accepted.
TEST(ConfigSchema, AtMostRefusesAboveTheBoundWithItsReason) {
  const Field fd = Field{"m", "d"}.Positive().AtMost(1000, "beyond a kilometre");
  EXPECT_NO_THROW(CheckField("k", 1000.0, fd));
  try {
    CheckField("k", 1000.5, fd);
    ADD_FAILURE() << "1000.5 accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "k");
    EXPECT_EQ(std::string(e.what()), "k: 1000.5 must be <= 1000.0 (m): beyond a kilometre");
  }
  EXPECT_THROW(CheckField("k", 0.0, fd), ConfigError);  // the lower bound still holds
  const Field fi = Field{"-", "d"}.AtLeast(1).AtMost(64, "too many");
  EXPECT_NO_THROW(CheckField("n", 64, fi));
  try {
    CheckField("n", 65, fi);
    ADD_FAILURE() << "65 accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), "n: 65 must be an integer <= 64.0: too many");
  }
  EXPECT_THROW(CheckField("n", 0, fi), ConfigError);
}

TEST(ConfigSchema, UpperBoundsRefuseValuesNoNetHas) {
  // The values of fuzz_cli.py's hangs (test/fuzz/regressions.json), refused at load naming the key.
  ExpectError({"net.side_length=4294967296"}, "net.side_length", "must be <= 1000.0 (m): a net side beyond");
  ExpectError({"net.young_modulus=9223372036854775808"}, "net.young_modulus", "diamond");
  ExpectError({"net.damping_ratio=1e9"}, "net.damping_ratio", "critical");
  EXPECT_NO_THROW(test::Config({"net.side_length=1000"}));
  EXPECT_NO_THROW(test::Config({"net.damping_ratio=100"}));
}

// The explicit step's floor (fixed_step.h kMinExplicitStep): parameters whose stability limit
// falls below 1e-8 s are refused naming the keys that set it, the one changed from its default
// first; CVODE methods have no such floor; the shipped nets are far above it.
TEST(ConfigSchema, ExplicitStepFloorNamesTheKeysThatSetIt) {
  ExpectError({"net.first_natural_frequency=1e-9"}, "net.first_natural_frequency", "times critical");
  ExpectError({"net.first_natural_frequency=1e-9"}, "net.first_natural_frequency", "net.damping_ratio = 0.1");
  ExpectError({"net.damping_ratio=100", "net.first_natural_frequency=100"}, "net.damping_ratio",
              "net.first_natural_frequency = 100.0");
  ExpectError({"net.corner_thread_length=1e-9"}, "net.corner_thread_length", "a corner thread");
  ExpectError({"net.side_length=1e-9"}, "net.side_length", "a grid thread");
  ExpectError({"net.knot_density=0", "net.thread_density=1e-12"}, "net.knot_density", "net.thread_density = 1e-12");
  ExpectError({"net.knot_density=0", "net.thread_density=1e-12"}, "net.knot_density", "below its floor 1e-08 s");
  ExpectError({"solver.fixed_step=1e-300"}, "solver.fixed_step", "floor");
  EXPECT_NO_THROW(test::Config({"net.first_natural_frequency=1e-9", "solver.method=bdf-klu"}));
  EXPECT_NO_THROW(test::Config({"solver.fixed_step=1e-8"}));
  for (const char* scenario : {"net_default", "net_air", "net_drag_free"}) {
    const std::string path = DataDir() + "/scenarios/" + scenario + ".yaml";
    EXPECT_NO_THROW(LoadConfig<NetShotConfig>(path, {"solver.method=explicit"})) << path;
  }
}

// The physical net of issue 9 (data/nets/default.yaml since 2026-12-25) as keys
// over the in-class defaults, so that the test reads the same on either branch.
const std::vector<std::string> kPhysicalNet = {
    "net.drag_model=air",       "net.drag_coefficient=1.0", "net.corner_mass=0.25",
    "net.corner_radius=0.0197", "net.damping_ratio=0.025",  "net.first_natural_frequency=80",
    "solver.damping=split",     "launch.spread_angle_deg=20"};
std::vector<std::string> Physical(std::vector<std::string> sets) {
  sets.insert(sets.begin(), kPhysicalNet.begin(), kPhysicalNet.end());
  return sets;
}

// solver.damping split takes the undamped step and pays for the damping in its stage (2 s x
// repeats applications of C per step, split_damping.h CountSplitStages); the explicit step's floor
// counts that work (net_model.cc CheckExplicitStep). fuzz_cli.py's #4192 and #5904 (test/fuzz/
// regressions.json) hung on the physical net (> 30 s for 0.01 s of flight) and are refused here
// naming their key; the physical net itself, the largest legal damping ratio on it and the same
// values under CVODE pass.
TEST(ConfigSchema, ExplicitStepFloorCountsTheSplitStagesWork) {
  ExpectError(Physical({"net.first_natural_frequency=1e-9"}), "net.first_natural_frequency", "split's stage");
  ExpectError(Physical({"net.first_natural_frequency=1e-9"}), "net.first_natural_frequency", "x 64 Chebyshev stages");
  ExpectError(Physical({"net.first_natural_frequency=1e-9"}), "net.first_natural_frequency",
              "net.damping_ratio = 0.025");
  ExpectError(Physical({"net.corner_thread_length=1e-9"}), "net.corner_thread_length", "split's stage");
  ExpectError(Physical({"net.corner_thread_length=1e-9"}), "net.corner_thread_length", "below the explicit step's floor");
  // A net that would take 1e-4 rad/s for its first mode (zeta_max 5e5): refused through the net at a
  // fixed step below the stability limit, naming solver.fixed_step above it.
  ExpectError(Physical({"net.first_natural_frequency=1e-4", "solver.fixed_step=1e-5"}),
              "net.first_natural_frequency", "split's stage");
  ExpectError(Physical({"net.first_natural_frequency=1e-4", "solver.fixed_step=1e-3", "output.rate_hz=100"}),
              "solver.fixed_step", "above the stability limit");
  // A fixed step at the floor on a net whose auto step passes: the step is named (the stage's 2
  // applications a step double its work).
  ExpectError(Physical({"solver.fixed_step=1e-8"}), "solver.fixed_step", "raise it to about 2e-08 s");
  EXPECT_NO_THROW(test::Config(Physical({"solver.fixed_step=3e-8"})));
  // The force law's step still has its own floor (the stage does not hide it).
  ExpectError(Physical({"net.first_natural_frequency=1e-9", "solver.damping=force"}), "net.first_natural_frequency",
              "puts the explicit step");
  EXPECT_NO_THROW(test::Config(Physical({})));
  EXPECT_NO_THROW(test::Config(Physical({"net.damping_ratio=100"})));  // the schema's largest: expensive, legal
  EXPECT_NO_THROW(test::Config(Physical({"net.first_natural_frequency=1e-9", "solver.method=bdf-klu"})));
  EXPECT_NO_THROW(test::Config(Physical({"net.corner_thread_length=1e-9", "solver.explicit_scheme=rk4",
                                         "solver.fixed_step=1e-8"})));  // rk4 keeps the dashpot in the force
  // The bound is the stated one: the stage's work per step, 1 + 0.5 A steps of h, against 1e-8 s.
  for (const double f : {1e-2, 1e-3, 3e-4, 1e-4}) {
    const std::vector<std::string> sets = Physical({"net.first_natural_frequency=" + std::to_string(f)});
    YAML::Node root(YAML::NodeType::Map);
    ApplyOverrides(root, sets);
    NetShotConfig c;
    YamlReader reader(root, "");
    c.Visit(reader);  // the schema without Validate
    double h = 0;
    const SplitStageCount n = SplitStageWork(c, &h);
    const bool refused = h / (1 + kSplitStageApplicationCost * n.applications) < kMinExplicitStep;
    bool threw = false;
    try {
      c.Validate();
    } catch (const ConfigError& e) {
      threw = true;
      EXPECT_EQ(e.key(), "net.first_natural_frequency") << e.what();
    }
    std::printf("[ stage floor ] first_natural_frequency %g: h %.3g s, %.3g applications, refused %d\n", f, h,
                n.applications, threw);
    EXPECT_EQ(threw, refused) << f;
  }
}

// The explicit shot's cost estimate (net/shot_cost.h) against the integrator's own count: the
// steps and the step DriveFixedSteps takes, for the auto step, a fixed step that does not divide
// the output interval, and an output rate above the step's own rate.
TEST(ShotCost, StepsAndStepAreTheIntegratorsOwn) {
  for (const std::vector<std::string>& sets :
       {std::vector<std::string>{"duration=0.02"}, {"duration=0.02", "solver.fixed_step=3e-5"},
        {"duration=0.005", "output.rate_hz=40000"}, {"duration=0.01", "net.nodes_per_side=7", "output.rate_hz=300"},
        {"duration=0.01", "solver.explicit_scheme=rk4"}}) {
    const NetShotConfig c = test::Config(sets);
    const ShotCost e = EstimateShotCost(c);
    const NetShotResult r = SimulateNet(c);
    ASSERT_TRUE(e.predictable);
    EXPECT_EQ(e.nodes, r.model.num_nodes) << sets.back();
    EXPECT_EQ(e.steps, double(r.stats.steps)) << sets.back();
    EXPECT_NEAR(e.step, r.stats.fixed_step, 1e-15) << sets.back();
    // The measured cost per node-step: 11 ns (4 RHS per step for RK4).
    EXPECT_NEAR(e.cpu_seconds, e.nodes * e.steps * 11e-9 * (sets.back() == "solver.explicit_scheme=rk4" ? 4 : 1),
                1e-12);
  }
  EXPECT_FALSE(EstimateShotCost(test::Config({"solver.method=adams"})).predictable);  // CVODE: no step count
  // solver.damping split: the stage's applications of C per step count at half a step each
  // (shot_cost.h kSplitStageApplicationCost); the steps are still the integrator's.
  {
    const NetShotConfig c = test::Config(Physical({"duration=0.01"}));
    const ShotCost e = EstimateShotCost(c);
    const NetShotResult r = SimulateNet(c);
    EXPECT_EQ(e.steps, double(r.stats.steps));
    EXPECT_NEAR(e.step, r.stats.fixed_step, 1e-15);
    SplitDamping stage(r.model);
    EXPECT_EQ(e.stage_applications, 2.0 * stage.StagesFor(r.stats.fixed_step));
    EXPECT_GT(e.stage_applications, 0);
    EXPECT_NEAR(e.cpu_seconds, e.nodes * e.steps * 11e-9 * (1 + 0.5 * e.stage_applications), 1e-12);
    EXPECT_NE(e.what.find("applications of the split damping stage"), std::string::npos) << e.what;
  }
}

// The --quiet limit names the factor that makes the shot large against the default shot, as the
// command's user set it, and stays out of the way of shots below it, of solver.timeout and of CVODE.
TEST(ShotCost, QuietLimitNamesTheLargestFactor) {
  auto key_of = [](const std::vector<std::string>& sets, const ShotCostKeys& keys = {}) -> std::string {
    try {
      CheckQuietShotCost(test::Config(sets), keys);
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("above the --quiet limit of 60 s"), std::string::npos) << e.what();
      return e.key();
    }
    return "";
  };
  EXPECT_EQ(key_of({"net.nodes_per_side=1000", "duration=0.01"}), "net.nodes_per_side");  // 24 ns/node-step
  // (the default net flies 100 s, duration's bound, in ~6 s: duration is the factor of a larger net)
  EXPECT_EQ(key_of({"duration=99", "net.nodes_per_side=60", "output.rate_hz=100"}), "duration");
  EXPECT_EQ(key_of({"duration=10", "solver.fixed_step=1e-7"}), "solver.fixed_step");
  // The auto step is named by the key that sets its stability limit (as the step's floor does).
  EXPECT_EQ(key_of({"duration=20", "net.damping_ratio=100"}), "net.damping_ratio");
  EXPECT_EQ(key_of({"duration=20", "net.corner_thread_length=1e-5"}), "net.corner_thread_length");
  // The split stage's work: named by the key that sets the damping of the fastest mode.
  EXPECT_EQ(key_of(Physical({"duration=20", "net.first_natural_frequency=0.1"})), "net.first_natural_frequency");
  // Samples closer than the step force it down: a factor of the estimate, though never alone above
  // the limit (the memory guard keeps rows x nodes <= 1.8e8, ~4 s of steps at one per row).
  const ShotCost dense = EstimateShotCost(test::Config({"duration=0.01", "output.rate_hz=1e6"}));
  EXPECT_EQ(dense.factor, "output.rate_hz");
  EXPECT_EQ(dense.steps, 1e4);
  const ShotCostKeys truth{"validation.window", "validation.table", "'t.json'", "validation.output_rate_hz"};
  EXPECT_EQ(key_of({"duration=99", "net.nodes_per_side=60", "output.rate_hz=100"}, truth), "validation.window");
  EXPECT_EQ(key_of({"net.nodes_per_side=1000", "duration=0.01"}, truth), "validation.table");
  EXPECT_EQ(key_of({"duration=20", "net.damping_ratio=100"}, truth), "validation.table");
  // Below the limit, bounded by solver.timeout, or not predictable: no error.
  EXPECT_EQ(key_of({"duration=99"}), "");
  EXPECT_EQ(key_of({"net.nodes_per_side=1000", "duration=0.01", "solver.timeout=5"}), "");
  EXPECT_EQ(key_of({"net.nodes_per_side=1000", "duration=0.01", "solver.method=adams"}), "");
  // The limit is the stated one: just below 60 s of CPU passes, just above does not.
  const std::vector<std::string> big = {"net.nodes_per_side=60", "output.rate_hz=100"};
  const double per_second = EstimateShotCost(test::Config({"duration=1", big[0], big[1]})).cpu_seconds;
  ASSERT_GT(per_second, 61.0 / 100);
  EXPECT_EQ(key_of({"duration=" + std::to_string(59.0 / per_second), big[0], big[1]}), "");
  EXPECT_EQ(key_of({"duration=" + std::to_string(61.0 / per_second), big[0], big[1]}), "duration");
}

// A scored shot's output rate is bounded (shot_cost.h kMaxScoredShotRateHz): 1e6 Hz hung a replay.
TEST(ConfigSchema, ScoredShotRateIsBounded) {
  EXPECT_NO_THROW(ReadConfig<ValidationConfig>(YAML::Load("validation: {output_rate_hz: 10000}")));
  try {
    ReadConfig<ValidationConfig>(YAML::Load("validation: {output_rate_hz: 1e6}"));
    ADD_FAILURE() << "validation.output_rate_hz = 1e6 accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "validation.output_rate_hz");
    EXPECT_NE(std::string(e.what()).find("must be <= 10000"), std::string::npos) << e.what();
  }
}

TEST(ConfigSchema, AQuotedStringIsNeverANumber) {
  // duration: '1e3' in a file, or --set "duration='1e3'", is text: an error naming the key, the
  // text and the quotes, for every numeric kind (double, int, seed, vector element, auto, bool).
  ExpectError({"duration='1e3'"}, "duration", "quoted");
  ExpectError({"duration=\"0.5\""}, "duration", "'0.5' (a quoted string) must be a number");
  ExpectError({"duration=!!str 0.5"}, "duration", "quoted");
  ExpectError({"net.nodes_per_side='11'"}, "net.nodes_per_side", "must be an integer");
  ExpectError({"seed='7'"}, "seed", "quoted");
  ExpectError({"launch.direction=[1, '0', 0]"}, "launch.direction[1]", "quoted");
  ExpectError({"net.first_natural_frequency='100'"}, "net.first_natural_frequency", "quoted");
  ExpectError({"output.nodes='true'"}, "output.nodes", "quoted");
  // The same numbers unquoted are fine, and so is a quoted word for a word-valued key.
  const NetShotConfig ok = test::Config({"duration=1e-2", "net.nodes_per_side=11", "seed=7",
                                         "net.first_natural_frequency=auto", "solver.method='adams'"});
  EXPECT_EQ(ok.duration, 1e-2);
  EXPECT_EQ(ok.solver.method, "adams");
  // From a file: a quoted value survives the includes merge as text.
  const auto dir = test::ScratchPath("core_test_quoted");
  std::filesystem::create_directories(dir);
  {
    std::ofstream(dir / "base.yaml") << "duration: 0.2\n";
    std::ofstream(dir / "top.yaml") << "includes: [base.yaml]\nsolver:\n  rtol: \"1e-6\"\n";
  }
  try {
    ReadConfig<NetShotConfig>(LoadYamlWithIncludes((dir / "top.yaml").string()));
    ADD_FAILURE() << "a quoted rtol in a file was read as a number";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "solver.rtol") << e.what();
  }
  std::filesystem::remove_all(dir);
  // The resolved config (nodes built in code, no tags) still reads back as numbers.
  const NetShotConfig back = ReadConfig<NetShotConfig>(YAML::Load(ToYaml(ok)));
  EXPECT_EQ(ToYaml(back), ToYaml(ok));
}

TEST(ConfigSchema, MissingFileIsAConfigError) {
  EXPECT_THROW(LoadYamlWithIncludes("/nonexistent/x.yaml"), ConfigError);
}

TEST(ConfigSchema, APathTheSystemRefusesIsAConfigErrorNamingItsKey) {
  // A name longer than NAME_MAX, or a path through a regular file, makes std::filesystem throw
  // (found by the config fuzzer: an include mutated to a 5,000-character name). Both are errors
  // naming the key that holds the path, for the top-level file and for an include alike.
  const auto dir = test::ScratchPath("core_test_badpath");
  std::filesystem::create_directories(dir);
  const std::string too_long(5000, 'd');
  {
    std::ofstream(dir / "plain.yaml") << "duration: 0.2\n";
    std::ofstream(dir / "long_include.yaml") << "includes: [" << too_long << ".yaml]\n";
    std::ofstream(dir / "through_file.yaml") << "includes: [plain.yaml/x.yaml]\n";
  }
  const auto key_of = [](const std::string& path) {
    try {
      LoadYamlWithIncludes(path);
    } catch (const ConfigError& e) {
      return e.key();
    }
    return std::string("(loaded)");
  };
  EXPECT_EQ(key_of((dir / "long_include.yaml").string()), "includes");
  EXPECT_EQ(key_of((dir / "through_file.yaml").string()), "includes");
  EXPECT_EQ(key_of((dir / (too_long + ".yaml")).string()), "config file");
  std::filesystem::remove_all(dir);
}

TEST(Rng, StreamsAreSeededAndIndependentOfEachOther) {
  auto a = RngStreams(5).Stream("targets");
  auto b = RngStreams(5).Stream("targets");
  auto c = RngStreams(5).Stream("noise");
  auto d = RngStreams(6).Stream("targets");
  const auto x = a();
  EXPECT_EQ(x, b());
  EXPECT_NE(x, c());
  EXPECT_NE(x, d());
}

TEST(Npz, WritesNumpyReadableHeaderAndData) {
  const std::string path = (test::ScratchPath("test.npz")).string();
  WriteNpz(path, {{"a", {2, 3}, {1, 2, 3, 4, 5, 6}, {}, false}, {"b", {2}, {}, {7, 8}, true}});
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(bytes.substr(0, 4), std::string("PK\x03\x04", 4));
  EXPECT_NE(bytes.find("a.npy"), std::string::npos);
  EXPECT_NE(bytes.find("'shape': (2, 3)"), std::string::npos);
  EXPECT_NE(bytes.find("'descr': '<i4'"), std::string::npos);
  // The .npy header (magic + length + dict) is padded to a multiple of 64 bytes.
  const auto magic = bytes.find("\x93NUMPY");
  const unsigned hl = static_cast<unsigned char>(bytes[magic + 8]) | (static_cast<unsigned char>(bytes[magic + 9]) << 8);
  EXPECT_EQ((10 + hl) % 64, 0u);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace netcatch
