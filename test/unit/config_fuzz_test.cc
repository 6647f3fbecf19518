// The YAML loader + config schema under fuzzing (issue 13, deliverable 1): a deterministic mutation
// driver of the fuzz target test/fuzz/config_fuzz_target.h. Seeds are the shipped configs
// (data/scenarios/*.yaml, data/nets/*.yaml); each case applies 1-4 seeded mutations (byte flips,
// deletions, truncations, duplicated / spliced / re-indented lines, scalars replaced by hostile
// tokens: non-finite, huge, quoted numbers, lists for scalars, anchors, tags; unknown keys; `--set`
// overrides of real keys with such tokens) and loads the result as every command's config type.
// Passes only when every outcome is a config or a ConfigError naming a key, and an accepted config
// loads back to itself; under ASan/UBSan (label unit) a memory error fails it too.
//   NETCATCH_FUZZ_CASES=N   cases (default 4000, ~5 s; the sanitizer run of bootstrap.sh uses 800; by
//                           hand e.g. 200000. A planted bug in the number parser that fires on one
//                           hostile token in one field is found ~once per 1,200 cases)
//   NETCATCH_FUZZ_SEED=S    seed (default 1); case i depends only on S and i
//   NETCATCH_FUZZ_ONLY=I    run case I alone (the reproducer printed on a failure)
// With clang, test/fuzz/config_libfuzzer.cc runs the same target under libFuzzer.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "../fuzz/config_fuzz_target.h"
#include "netcatch/core/config.h"
#include "netcatch/core/rng.h"

namespace netcatch::fuzz {
namespace {

namespace fs = std::filesystem;

long EnvLong(const char* name, long fallback) {
  const char* v = std::getenv(name);
  return v && *v ? std::strtol(v, nullptr, 10) : fallback;
}

std::string ReadFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<std::string> Lines(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream ss(s);
  for (std::string line; std::getline(ss, line);) out.push_back(line);
  return out;
}

std::string Join(const std::vector<std::string>& lines) {
  std::string s;
  for (const auto& l : lines) s += l + "\n";
  return s;
}

// Dotted paths of every scalar / sequence in a YAML tree (the keys an override may name).
void CollectKeys(const YAML::Node& n, const std::string& prefix, std::vector<std::string>& out) {
  if (!n.IsMap()) {
    if (!prefix.empty()) out.push_back(prefix);
    return;
  }
  for (const auto& kv : n) {
    const std::string k = kv.first.as<std::string>();
    if (k == "includes") continue;
    CollectKeys(kv.second, prefix.empty() ? k : prefix + "." + k, out);
  }
}

const std::vector<std::string>& Tokens() {
  static const std::vector<std::string> t = {
      "nan", ".nan", ".inf", "-.inf", "inf", "1e308", "-1e308", "1e999", "1e-320", "0", "-0", "-1", "-1e9",
      "0.5", "3", "1e6", "2147483648", "-2147483649", "18446744073709551616", "0x10", "1e3s", "1.5.5",
      "'1'", "\"2.5\"", "''", "\"\"", "[]", "{}", "[1, 2]", "[1, 2, 3]", "[[1]]", "[nan, 0, 0]",
      "{a: 1}", "~", "null", "true", "false", "yes", "off", "*a", "&a 3", "!!binary aGk=", "!!str 4",
      "? x", "- 1", "[", "{", "'", "\"", "a: b: c", "|\n  text", ">-", "%YAML 1.2", "---", "...",
      std::string(5000, '9'), std::string(300, '['), "auto", "none", "bullet", "cvode_bdf", "free", "circle"};
  return t;
}

class Mutator {
 public:
  Mutator(std::vector<std::string> corpus, std::vector<std::string> keys)
      : corpus_(std::move(corpus)), keys_(std::move(keys)) {}

  // Case i of seed s: the same bytes whatever the number of cases.
  std::string Case(std::uint64_t seed, long i) const {
    std::mt19937_64 rng = RngStreams(seed).Stream("config_fuzz_case_" + std::to_string(i));
    auto pick = [&](std::size_t n) { return static_cast<std::size_t>(rng() % std::max<std::size_t>(n, 1)); };
    std::string s = corpus_[pick(corpus_.size())];
    std::vector<std::string> sets;
    const int n_mut = 1 + static_cast<int>(pick(4));
    for (int m = 0; m < n_mut; ++m) {
      std::vector<std::string> lines = Lines(s);
      const std::string& tok = Tokens()[pick(Tokens().size())];
      switch (pick(11)) {
        case 0:  // flip a byte
          if (!s.empty()) s[pick(s.size())] ^= static_cast<char>(1 + pick(255));
          break;
        case 1:  // delete a short range
          if (!s.empty()) { const std::size_t at = pick(s.size()); s.erase(at, 1 + pick(16)); }
          break;
        case 2:  // truncate
          s.resize(pick(s.size() + 1));
          break;
        case 3:  // duplicate a line
          if (!lines.empty()) { const std::size_t k = pick(lines.size()); lines.insert(lines.begin() + long(k), lines[k]); s = Join(lines); }
          break;
        case 4:  // splice a line of another seed
        {
          const auto other = Lines(corpus_[pick(corpus_.size())]);
          if (!lines.empty() && !other.empty()) { lines[pick(lines.size())] = other[pick(other.size())]; s = Join(lines); }
          break;
        }
        case 5:  // re-indent a line
          if (!lines.empty()) {
            std::string& l = lines[pick(lines.size())];
            if (pick(2) && l.rfind("  ", 0) == 0) l.erase(0, 2); else l.insert(0, "  ");
            s = Join(lines);
          }
          break;
        case 6:  // insert a hostile token anywhere
          s.insert(pick(s.size() + 1), tok);
          break;
        case 7:
        case 8:  // replace a value (after "key:") with a hostile token
          if (!lines.empty()) {
            for (int tries = 0; tries < 8; ++tries) {
              std::string& l = lines[pick(lines.size())];
              const std::size_t colon = l.find(':');
              if (colon == std::string::npos || l.find('#') < colon) continue;
              l = l.substr(0, colon + 1) + " " + tok;
              break;
            }
            s = Join(lines);
          }
          break;
        case 9:  // an unknown key, top level or nested
          lines.insert(lines.begin() + long(pick(lines.size() + 1)), (pick(2) ? "" : "  ") + std::string("zz_unknown: ") + tok);
          s = Join(lines);
          break;
        default:  // a --set override of a real key
          if (!keys_.empty()) sets.push_back(keys_[pick(keys_.size())] + (pick(8) ? "" : ".sub") + "=" + tok);
          break;
      }
    }
    if (!sets.empty()) {
      s.push_back('\0');
      for (const auto& o : sets) s += o + "\n";
    }
    return s;
  }

 private:
  std::vector<std::string> corpus_;
  std::vector<std::string> keys_;
};

TEST(ConfigFuzz, EveryMutatedConfigLoadsOrNamesItsKey) {
  std::vector<std::string> corpus, keys;
  for (const char* sub : {"scenarios", "nets", "calibration"}) {
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(fs::path(DataDir()) / sub))
      if (e.path().extension() == ".yaml") files.push_back(e.path());
    std::sort(files.begin(), files.end());  // directory order is not deterministic
    for (const auto& p : files) {
      corpus.push_back(ReadFile(p));
      CollectKeys(YAML::LoadFile(p.string()), "", keys);
    }
  }
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  ASSERT_GE(corpus.size(), 8u);
  ASSERT_GE(keys.size(), 50u);
  const Mutator mut(corpus, keys);

  const std::uint64_t seed = static_cast<std::uint64_t>(EnvLong("NETCATCH_FUZZ_SEED", 1));
  const long only = EnvLong("NETCATCH_FUZZ_ONLY", -1);
  const long cases = only >= 0 ? 1 : EnvLong("NETCATCH_FUZZ_CASES", 4000);
  const fs::path scratch = fs::temp_directory_path() / ("netcatch_config_fuzz_" + std::to_string(::getpid()));
  fs::create_directories(scratch);

  const auto& names = ConfigTypeNames();
  std::vector<std::array<long, 3>> tally(names.size(), {0, 0, 0});
  long bugs = 0;
  for (long k = 0; k < cases; ++k) {
    const long i = only >= 0 ? only : k;
    const std::string input = mut.Case(seed, i);
    const CaseResult r =
        FuzzConfigOnce(reinterpret_cast<const std::uint8_t*>(input.data()), input.size(), scratch.string());
    ASSERT_EQ(r.outcomes.size(), names.size());
    for (std::size_t t = 0; t < names.size(); ++t) ++tally[t][static_cast<int>(r.outcomes[t])];
    if (!r.bug.empty() && ++bugs <= 5) {
      const fs::path saved = fs::temp_directory_path() / ("netcatch_config_fuzz_case_" + std::to_string(i) + ".bin");
      std::ofstream(saved, std::ios::binary) << input;
      ADD_FAILURE() << "case " << i << " (seed " << seed << "): " << r.bug << "\n  input saved to " << saved
                    << "\n  rerun: NETCATCH_FUZZ_SEED=" << seed << " NETCATCH_FUZZ_ONLY=" << i
                    << " config_fuzz_test";
    }
  }
  fs::remove_all(scratch);
  std::cout << "config fuzz: " << cases << " cases, seed " << seed << ", " << bugs << " bugs\n"
            << "  type               accepted  config_error  bug\n";
  long accepted = 0, refused = 0;
  for (std::size_t t = 0; t < names.size(); ++t) {
    std::printf("  %-18s %8ld %13ld %4ld\n", names[t].c_str(), tally[t][0], tally[t][1], tally[t][2]);
    accepted += tally[t][0];
    refused += tally[t][1];
  }
  EXPECT_EQ(bugs, 0);
  if (only < 0 && cases >= 200) {
    // The driver reaches both sides of the schema: a fuzzer whose inputs are all garbage (or all
    // harmless) would exercise only the parser (or only the happy path).
    const double n = static_cast<double>(cases * static_cast<long>(names.size()));
    EXPECT_GT(accepted / n, 0.03) << "too few mutated configs are accepted";
    EXPECT_GT(refused / n, 0.30) << "too few mutated configs are refused";
  }
}

}  // namespace
}  // namespace netcatch::fuzz
