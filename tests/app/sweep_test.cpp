#include "app/sweep.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>

#include "app/verbs.hpp"

namespace roughscan::app {
namespace {
namespace fs = std::filesystem;
using ::testing::HasSubstr;

// A scratch folder with a base scenario file beside the sweep file.
class SweepTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("sweep_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "sweeps");
    std::ofstream(dir_ / "base.yaml") << "name: base\n";
  }
  void TearDown() override { fs::remove_all(dir_); }

  SweepSpec Parse(const std::string& text, const OverrideCheck& check = {}) {
    return ParseSweep(text, dir_ / "sweeps" / "s.yaml", check);
  }

  // The message of the InputError that parsing `text` throws ("" when it does not throw).
  std::string ErrorOf(const std::string& text, const OverrideCheck& check = {}) {
    try {
      Parse(text, check);
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  }

  fs::path dir_;
};

TEST_F(SweepTest, ParsesBaseListsRangesAndSeeds) {
  const SweepSpec spec = Parse(
      "base: ../base.yaml\n"
      "seeds: [3, 1]\n"
      "set: {frames: 20, sensor: {laser: {stripes: 2}}}\n"
      "axes:\n"
      "  sensor.laser.power_mw: {from: 0.5, to: 50, steps: 3, scale: log}\n"
      "  lighting.sun.irradiance_w_m2: {from: 0, to: 1000, steps: 5}\n"
      "  processing.detrend: [ls, huber]\n"
      "  processing.scales_m: [[0.01, 0.1]]\n");
  EXPECT_EQ(spec.base, (dir_ / "base.yaml").lexically_normal());
  EXPECT_EQ(spec.name, "s");
  EXPECT_EQ(spec.seeds, (std::vector<std::uint64_t>{3, 1}));
  ASSERT_EQ(spec.fixed.size(), 2u);
  EXPECT_EQ(spec.fixed[0], SetOverride("frames", "20"));
  EXPECT_EQ(spec.fixed[1], SetOverride("sensor.laser.stripes", "2"));
  ASSERT_EQ(spec.axes.size(), 4u);
  // Geometric: 0.5 * 10^k.
  EXPECT_EQ(spec.axes[0].values, (std::vector<std::string>{"0.5", "5", "50"}));
  EXPECT_EQ(spec.axes[1].values, (std::vector<std::string>{"0", "250", "500", "750", "1000"}));
  EXPECT_EQ(spec.axes[2].values, (std::vector<std::string>{"ls", "huber"}));
  EXPECT_EQ(spec.axes[3].values, (std::vector<std::string>{"[0.01, 0.1]"}));
  EXPECT_EQ(spec.axes[1].line, 6);
}

TEST_F(SweepTest, GridHasFirstAxisSlowestAndSeedsInnermost) {
  const SweepSpec spec =
      Parse("base: ../base.yaml\nseeds: [7, 8]\naxes:\n  a.x: [1, 2, 3]\n  b.y: [p, q]\n");
  const std::vector<SweepRun> runs = ExpandRuns(spec);
  ASSERT_EQ(runs.size(), 3u * 2u * 2u);
  for (std::size_t i = 0; i < runs.size(); ++i) {
    EXPECT_EQ(runs[i].index, i);
    // index = ((x * 2) + y) * 2 + seed
    const std::size_t x = i / 4;
    const std::size_t y = (i / 2) % 2;
    EXPECT_EQ(runs[i].params[0], SetOverride("a.x", std::to_string(x + 1)));
    EXPECT_EQ(runs[i].params[1], SetOverride("b.y", y == 0 ? "p" : "q"));
    EXPECT_EQ(runs[i].seed, i % 2 == 0 ? 7u : 8u);
  }
  std::set<std::string> keys;
  for (const auto& r : runs) keys.insert(r.key);
  EXPECT_EQ(keys.size(), runs.size());
}

TEST_F(SweepTest, RandomAxesAreSampledJointlyInRangeAndReproducibly) {
  const std::string text =
      "base: ../base.yaml\nseeds: [1]\nrandom_seed: 11\naxes:\n"
      "  a.x: {random: 50, from: 2, to: 3}\n"
      "  b.y: [u, v]\n"
      "  c.z: {random: 50, from: 0.001, to: 1, scale: log}\n";
  const SweepSpec spec = Parse(text);
  const std::vector<SweepRun> runs = ExpandRuns(spec);
  // One joint random dimension of 50 points times the 2-value list.
  ASSERT_EQ(runs.size(), 100u);
  for (const std::string& v : spec.axes[0].values) {
    const double x = std::stod(v);
    EXPECT_GE(x, 2.0);
    EXPECT_LT(x, 3.0);
  }
  // Log-uniform: log10 z uniform in [-3, 0), so about half the samples lie below 10^-1.5.
  int below = 0;
  for (const std::string& v : spec.axes[2].values) {
    const double z = std::stod(v);
    EXPECT_GE(z, 0.001);
    EXPECT_LT(z, 1.0);
    below += z < std::pow(10.0, -1.5) ? 1 : 0;
  }
  EXPECT_GT(below, 12);
  EXPECT_LT(below, 38);
  // Run i pairs the i-th samples of both random axes.
  EXPECT_EQ(runs[0].params[0].second, spec.axes[0].values[0]);
  EXPECT_EQ(runs[0].params[2].second, spec.axes[2].values[0]);
  EXPECT_EQ(runs[2].params[0].second, spec.axes[0].values[1]);
  EXPECT_EQ(runs[2].params[2].second, spec.axes[2].values[1]);
  // Same seed, same samples; another random_seed, other samples.
  EXPECT_EQ(Parse(text).axes[0].values, spec.axes[0].values);
  std::string other = text;
  other.replace(other.find("11"), 2, "12");
  EXPECT_NE(Parse(other).axes[0].values, spec.axes[0].values);
}

TEST_F(SweepTest, TogetherAxesArePairedIntoOneDimensionWhereTheFirstStands) {
  const SweepSpec spec = Parse(
      "base: ../base.yaml\nseeds: [1]\naxes:\n"
      "  a.seed: {together: layout, values: [301, 302, 303]}\n"
      "  b.light: [0, 1000]\n"
      "  c.radius: {together: layout, values: [1, 1, 2]}\n");
  const std::vector<SweepRun> runs = ExpandRuns(spec);
  // One paired dimension of 3 points (first, slowest) times the 2-value list.
  ASSERT_EQ(runs.size(), 6u);
  const std::vector<std::string> seeds = {"301", "302", "303"};
  const std::vector<std::string> radii = {"1", "1", "2"};
  for (std::size_t i = 0; i < runs.size(); ++i) {
    EXPECT_EQ(runs[i].params[0], SetOverride("a.seed", seeds[i / 2]));
    EXPECT_EQ(runs[i].params[1], SetOverride("b.light", i % 2 == 0 ? "0" : "1000"));
    EXPECT_EQ(runs[i].params[2], SetOverride("c.radius", radii[i / 2]));
  }
  // A repeated value within one axis of a group is allowed; a repeated point is not, and
  // neither is a group whose axes differ in length.
  EXPECT_THAT(ErrorOf("base: ../base.yaml\nseeds: [1]\naxes:\n"
                      "  a.seed: {together: g, values: [1, 1]}\n"
                      "  c.radius: {together: g, values: [2, 2]}\n"),
              HasSubstr("group 'g' repeats the point a.seed=1, c.radius=2"));
  EXPECT_THAT(ErrorOf("base: ../base.yaml\nseeds: [1]\naxes:\n"
                      "  a.seed: {together: g, values: [1, 2]}\n"
                      "  c.radius: {together: g, values: [2, 2, 3]}\n"),
              HasSubstr("s.yaml:5:35: key 'axes.c.radius.values' must have as many values as "
                        "'a.seed' of group 'g' (2), got 3"));
  EXPECT_THAT(ErrorOf("base: ../base.yaml\nseeds: [1]\naxes:\n"
                      "  a.seed: {together: g, vals: [1, 2]}\n"),
              HasSubstr("key 'axes.a.seed.vals' is unknown; allowed with 'together': values"));
  // Two groups are two dimensions.
  const SweepSpec two = Parse(
      "base: ../base.yaml\nseeds: [1]\naxes:\n"
      "  a: {together: g, values: [1, 2]}\n  b: {together: h, values: [3, 4, 5]}\n"
      "  c: {together: g, values: [6, 7]}\n");
  EXPECT_EQ(ExpandRuns(two).size(), 6u);
}

TEST_F(SweepTest, Fnv1aMatchesPublishedTestVectors) {
  EXPECT_EQ(Fnv1a64(""), 0xcbf29ce484222325ULL);
  EXPECT_EQ(Fnv1a64("a"), 0xaf63dc4c8601ec8cULL);
  EXPECT_EQ(Fnv1a64("foobar"), 0x85944171f73967e8ULL);
}

TEST_F(SweepTest, RunKeyIsSlugPlusHashOfCanonicalText) {
  const std::vector<SetOverride> params = {{"sensor.laser.power_mw", "5"}, {"b", "x/y"}};
  const std::string key = RunKey(params, 3);
  EXPECT_EQ(key, "power_mw-5__b-x_y__seed-3-" +
                     Hex16(Fnv1a64("sensor.laser.power_mw=5\nb=x/y\nseed=3\n")));
  EXPECT_NE(RunKey(params, 4), key);
  EXPECT_NE(RunKey({{"sensor.laser.power_mw", "5"}, {"b", "x_y"}}, 3), key);
  const std::string long_value(300, 'v');
  EXPECT_LE(RunKey({{"k", long_value}}, 1).size(), 80u + 17u);
}

TEST_F(SweepTest, ShardsPartitionTheRunListDisjointlyAndEvenly) {
  const SweepSpec spec =
      Parse("base: ../base.yaml\nseeds: [1, 2]\naxes:\n  a: {from: 0, to: 1, steps: 11}\n");
  const std::vector<SweepRun> runs = ExpandRuns(spec);
  ASSERT_EQ(runs.size(), 22u);
  std::multiset<std::size_t> seen;
  for (int k = 0; k < 3; ++k) {
    const auto part = SelectShard(runs, ParseShard(std::to_string(k) + "/3"));
    EXPECT_GE(part.size(), 7u);
    EXPECT_LE(part.size(), 8u);
    for (std::size_t i = 1; i < part.size(); ++i) EXPECT_LT(part[i - 1].index, part[i].index);
    for (const auto& r : part) seen.insert(r.index);
  }
  ASSERT_EQ(seen.size(), runs.size());
  for (std::size_t i = 0; i < runs.size(); ++i) EXPECT_EQ(seen.count(i), 1u);
  EXPECT_THROW(ParseShard("3/3"), InputError);
  EXPECT_THROW(ParseShard("1"), InputError);
  EXPECT_THROW(ParseShard("a/2"), InputError);
  EXPECT_THROW(ParseShard("0/0"), InputError);
}

TEST_F(SweepTest, FingerprintChangesWithTheRunList) {
  const SweepSpec a = Parse("base: ../base.yaml\nseeds: [1]\naxes:\n  k: [1, 2]\n");
  const SweepSpec b = Parse("base: ../base.yaml\nseeds: [1]\naxes:\n  k: [1, 3]\n");
  EXPECT_EQ(SweepFingerprint(a, ExpandRuns(a)), SweepFingerprint(a, ExpandRuns(a)));
  EXPECT_NE(SweepFingerprint(a, ExpandRuns(a)), SweepFingerprint(b, ExpandRuns(b)));
}

TEST_F(SweepTest, BadFilesNameFileLineAndKey) {
  const std::string f = (dir_ / "sweeps" / "s.yaml").string();
  EXPECT_EQ(ErrorOf("base: ../base.yaml\nbogus: 1\nseeds: [1]\naxes: {k: [1]}\n"),
            f + ":2:1: key 'bogus' is unknown; allowed: base, name, seeds, set, random_seed, "
                "axes");
  EXPECT_EQ(
      ErrorOf("base: ../nope.yaml\nseeds: [1]\naxes: {k: [1]}\n"),
      f + ":1:7: key 'base' names '" + (dir_ / "nope.yaml").string() + "', which is not a file");
  EXPECT_THAT(ErrorOf("base: ../base.yaml\nseeds: [1]\naxes:\n  k: {from: 0, to: 1, steps: x}\n"),
              HasSubstr(f + ":4:30: key 'axes.k.steps' must be an integer"));
  EXPECT_THAT(ErrorOf("base: ../base.yaml\nseeds: [1]\naxes:\n  k: {from: a, to: 1, steps: 2}\n"),
              HasSubstr(f + ":4:13: key 'axes.k.from' must be a number, got 'a'"));
  EXPECT_THAT(ErrorOf("base: ../base.yaml\nseeds: [1]\naxes:\n  k: {from: 0, to: 1, stepz: 2}\n"),
              HasSubstr(f + ":4:23: key 'axes.k.stepz' is unknown"));
  EXPECT_THAT(ErrorOf("base: ../base.yaml\nseeds: [1, -2]\naxes: {k: [1]}\n"),
              HasSubstr(f + ":2:12: key 'seeds' must hold non-negative integers, got '-2'"));
  EXPECT_THAT(ErrorOf("base: ../base.yaml\naxes: {k: [1]}\n"), HasSubstr("key 'seeds' is missing"));
  EXPECT_THAT(ErrorOf("base: ../base.yaml\nseeds: [1]\naxes:\n  k: [1, 1]\n"),
              HasSubstr(f + ":4:6: key 'axes.k' repeats the value '1'"));
  EXPECT_THAT(ErrorOf("base: ../base.yaml\nseeds: [1]\naxes:\n  k: 5\n"),
              HasSubstr(f + ":4:6: key 'axes.k' must be a list"));
  EXPECT_THAT(ErrorOf("base: ../base.yaml\nseeds: [1]\naxes:\n  a: {random: 3, from: 0, to: 1}\n"
                      "  b: {random: 4, from: 0, to: 1}\n"),
              HasSubstr(f + ":5:15: key 'axes.b.random' must equal the other random axes'"));
  EXPECT_THAT(ErrorOf("base: ../base.yaml\nseeds: [1]\naxes:\n  a: {from: 0, to: 2, steps: 3, "
                      "scale: log}\n"),
              HasSubstr("key 'axes.a' with scale: log needs from > 0"));
  EXPECT_THAT(ErrorOf("base: ../base.yaml\nseeds: [1]\naxes:\n  'a b': [1]\n"),
              HasSubstr(f + ":4:3: key 'a b' is not a scenario path"));
  EXPECT_THAT(ErrorOf("base: ../base.yaml\nseeds: [1]\nset: {k: 1}\naxes:\n  k: [1]\n"),
              HasSubstr(f + ":5:3: key 'axes.k' is also fixed under 'set'"));
  EXPECT_THAT(ErrorOf("base: [\n"), HasSubstr(f + ":2:1: "));
}

TEST_F(SweepTest, SchemaCheckSeesEveryValueAndNamesItsLine) {
  std::vector<std::vector<SetOverride>> seen;
  const OverrideCheck check = [&seen](const fs::path& base, const std::vector<SetOverride>& o) {
    EXPECT_EQ(base.filename(), "base.yaml");
    seen.push_back(o);
    if (o.back().second == "-1") throw std::runtime_error("must be > 0, got -1");
  };
  Parse("base: ../base.yaml\nseeds: [1]\nset: {f: 2}\naxes:\n  k: [1, 3]\n", check);
  ASSERT_EQ(seen.size(), 3u);  // the fixed set alone, then each axis value on top of it
  EXPECT_EQ(seen[0], (std::vector<SetOverride>{{"f", "2"}}));
  EXPECT_EQ(seen[2], (std::vector<SetOverride>{{"f", "2"}, {"k", "3"}}));
  const std::string f = (dir_ / "sweeps" / "s.yaml").string();
  EXPECT_EQ(ErrorOf("base: ../base.yaml\nseeds: [1]\naxes:\n  k: [1, -1]\n", check),
            f + ":4:6: key 'axes.k' value '-1': must be > 0, got -1");
}

}  // namespace
}  // namespace roughscan::app
