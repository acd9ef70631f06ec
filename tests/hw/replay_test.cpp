// Replaying a simulator recording through the same pipeline gives the same roughness as
// the live simulator run, and the same scores against the truth: the recording (PNG frames,
// JSONL and the simulator's truth.jsonl) must lose nothing the core or the scorer uses. Runs
// in-process through app::RunScenario and app::RecordScenario.
#include "hw/replay.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <utility>
#include <vector>

#include "app/navigation_run.hpp"
#include "app/runner.hpp"
#include "app/scenario_loader.hpp"
#include "app/verb_record.hpp"
#include "app/verbs.hpp"

namespace roughscan::hw {
namespace {

namespace fs = std::filesystem;

// Six frames on a small terrain: enough for a running average with finite values, and
// short enough to keep the test to seconds.
std::vector<app::ScenarioOverride> Small(const std::string& backend) {
  std::vector<app::ScenarioOverride> o = {{"frames", "6", "test"},
                                          {"terrain.size_m", "[1.0, 0.6]", "test"}};
  if (!backend.empty()) o.push_back({"backend", backend, "test"});
  return o;
}

app::RunOutcome RunQuiet(const app::Scenario& s, const fs::path& out) {
  app::RunOptions o;
  o.out_dir = out;
  o.figures = false;
  o.progress = false;
  o.summary = nullptr;
  return app::RunScenario(s, o);
}

// The replay's scores against the truth the recording kept (app/recorded_truth.hpp) equal
// the live run's, bit for bit: the per-row truth (rows found, height RMSE), and the true
// profiles, which the recording answers exactly for the positions its own scoring asked
// about (the replay measures the same profiles): ground and paired truth, the errors, the
// true scaling exponent and profile parameters.
void ExpectReplayScoresLikeLive(const nlohmann::ordered_json& live,
                                const nlohmann::ordered_json& replay) {
  ASSERT_TRUE(live["roughness"]["ground_true_std_m"][5].is_number());
  EXPECT_EQ(replay["profile"], live["profile"]);
  for (const char* key :
       {"ground_true_std_m", "paired_true_std_m", "relative_error", "paired_relative_error"})
    EXPECT_EQ(replay["roughness"][key], live["roughness"][key]) << key;
  EXPECT_EQ(replay["scaling_exponent"], live["scaling_exponent"]);
  EXPECT_EQ(replay["profile_parameters"], live["profile_parameters"]);
  EXPECT_TRUE(live["profile_parameters"]["true"]["rq_m"].is_number());
}

// Runs the live scenario (quickstart with `live_extra` on top), records it, replays the
// recording with the plain quickstart scenario, and expects the same roughness at every
// scale: bit-identical frames and metadata give the same numbers, not merely close ones.
void ExpectReplayEqualsLive(const std::string& tag,
                            const std::vector<app::ScenarioOverride>& live_extra) {
  const fs::path scenario = fs::path(ROUGHSCAN_SOURCE_DIR) / "scenarios" / "quickstart.yaml";
  const fs::path tmp =
      fs::temp_directory_path() / ("roughscan_replay_" + tag + std::to_string(::getpid()));
  fs::remove_all(tmp);
  std::vector<app::ScenarioOverride> live_set = Small("");
  live_set.insert(live_set.end(), live_extra.begin(), live_extra.end());
  const app::Scenario live_scenario = app::LoadScenario(scenario, live_set);
  const app::RunOutcome live = RunQuiet(live_scenario, tmp / "live");
  ASSERT_EQ(app::RecordScenario(live_scenario, tmp / "rec", "png"), 6);
  const app::Scenario replay_scenario =
      app::LoadScenario(scenario, Small("replay:" + (tmp / "rec").string()));
  const app::RunOutcome replay = RunQuiet(replay_scenario, tmp / "replay");

  const auto& est_live = live.report["roughness"]["estimated_std_m"];
  const auto& est_replay = replay.report["roughness"]["estimated_std_m"];
  ASSERT_EQ(est_live.size(), live_scenario.processing.scales_m.size());
  ASSERT_EQ(est_replay.size(), est_live.size());
  int finite = 0;
  for (std::size_t k = 0; k < est_live.size(); ++k) {
    ASSERT_EQ(est_live[k].is_number(), est_replay[k].is_number()) << "scale " << k;
    if (!est_live[k].is_number()) continue;
    EXPECT_EQ(est_live[k].get<double>(), est_replay[k].get<double>()) << "scale " << k;
    ++finite;
  }
  EXPECT_GT(finite, 0);
  std::printf("replay vs live (%s): %d scales compared; 100 mm scale: live %.9g m, replay %.9g m\n",
              tag.c_str(), finite, est_live[5].is_number() ? est_live[5].get<double>() : NAN,
              est_replay[5].is_number() ? est_replay[5].get<double>() : NAN);
  EXPECT_EQ(replay.report["frames"], live.report["frames"]);
  ExpectReplayScoresLikeLive(live.report, replay.report);
  fs::remove_all(tmp);
}

TEST(ReplayTest, ReplayOfASimulatorRecordingGivesTheLiveRoughness) {
  ExpectReplayEqualsLive("same_", {});
}

TEST(ReplayTest, ReplayTriangulatesWithTheRecordedHeadNotTheScenarioDefault) {
  // Recorded with a 420 px lens; replayed by a scenario that leaves the focal length at its
  // default (450 px). The recording's own calibration must set the geometry, so the replay
  // still equals the live run; with the scenario's default head it would not.
  ExpectReplayEqualsLive("head_", {{"sensor.camera.focal_px", "420", "test"}});
}

TEST(ReplayTest, ReplaySaysWhenTheRecordingEnds) {
  // Four frames recorded, eight asked for: the run scores the four and warns, naming the
  // recording (the terminal prints the same line).
  const fs::path scenario = fs::path(ROUGHSCAN_SOURCE_DIR) / "scenarios" / "quickstart.yaml";
  const fs::path tmp =
      fs::temp_directory_path() / ("roughscan_replay_end_" + std::to_string(::getpid()));
  fs::remove_all(tmp);
  std::vector<app::ScenarioOverride> rec = Small("");
  rec[0].value = "4";
  ASSERT_EQ(app::RecordScenario(app::LoadScenario(scenario, rec), tmp / "rec", "png"), 4);
  std::vector<app::ScenarioOverride> play = Small("replay:" + (tmp / "rec").string());
  play[0].value = "8";
  const app::RunOutcome replay = RunQuiet(app::LoadScenario(scenario, play), tmp / "replay");
  EXPECT_EQ(replay.report["frames"], 4);
  std::string message;
  for (const auto& w : replay.report["warnings"])
    if (w["code"] == "stream_ended") message = w["message"].get<std::string>();
  EXPECT_NE(message.find("the recording ended after 4 of 8 frames"), std::string::npos) << message;
  fs::remove_all(tmp);
}

TEST(ReplayTest, ReplayOfTheStagesExperimentKeepsItsTrueProfile) {
  // Fig. 2 (scenarios/stripe_stages.yaml, stage frame 3 of 6): the replay's stage profile
  // equals the live one and its true heights come from the recording's kept truth, not
  // from a simulator; they match the live run's within the interpolation of the kept
  // 0.25 mm samples (app/recorded_truth.hpp), far below the 2.4 mm of one stripe pixel.
  const fs::path scenario = fs::path(ROUGHSCAN_SOURCE_DIR) / "scenarios" / "stripe_stages.yaml";
  const fs::path tmp =
      fs::temp_directory_path() / ("roughscan_replay_stages_" + std::to_string(::getpid()));
  fs::remove_all(tmp);
  std::vector<app::ScenarioOverride> set = {{"frames", "6", "test"},
                                            {"experiment.stages_frame", "3", "test"}};
  const app::Scenario live_scenario = app::LoadScenario(scenario, set);
  const app::RunOutcome live = RunQuiet(live_scenario, tmp / "live");
  ASSERT_EQ(app::RecordScenario(live_scenario, tmp / "rec", "png"), 6);
  set.push_back({"backend", "replay:" + (tmp / "rec").string(), "test"});
  const app::RunOutcome replay = RunQuiet(app::LoadScenario(scenario, set), tmp / "replay");
  EXPECT_EQ(replay.report["stages"], live.report["stages"]);
  // profile.csv: row,col_px,confidence,lateral_m,height_m,detrended_m,true_height_m,...
  const auto read = [](const fs::path& file) {
    std::vector<std::pair<double, double>> rows;  // (height_m, true_height_m)
    std::FILE* f = std::fopen(file.c_str(), "r");
    if (f == nullptr) return rows;
    char line[512];
    std::fgets(line, sizeof line, f);  // header
    while (std::fgets(line, sizeof line, f) != nullptr) {
      double v[8];
      char* p = line;
      for (double& x : v) {
        char* end = nullptr;
        x = std::strtod(p, &end);
        if (end == p) x = NAN;  // an empty cell
        p = std::strchr(end, ',') ? std::strchr(end, ',') + 1 : end;
      }
      rows.emplace_back(v[4], v[6]);
    }
    std::fclose(f);
    return rows;
  };
  const auto live_rows = read(tmp / "live" / "stages" / "profile.csv");
  const auto replay_rows = read(tmp / "replay" / "stages" / "profile.csv");
  ASSERT_EQ(replay_rows.size(), live_rows.size());
  ASSERT_GT(live_rows.size(), 100u);
  int compared = 0;
  for (std::size_t i = 0; i < live_rows.size(); ++i) {
    // The same height, or no height on both (a row the stray-row rule dropped).
    if (!(std::isnan(replay_rows[i].first) && std::isnan(live_rows[i].first))) {
      EXPECT_EQ(replay_rows[i].first, live_rows[i].first) << "row " << i;
    }
    if (std::isnan(live_rows[i].second)) continue;
    ASSERT_FALSE(std::isnan(replay_rows[i].second)) << "row " << i << ": no true height";
    EXPECT_NEAR(replay_rows[i].second, live_rows[i].second, 0.1e-3) << "row " << i;
    ++compared;
  }
  EXPECT_GT(compared, 100);
  fs::remove_all(tmp);
}

// A report section without its wall-clock keys ("..._ms_median"), which no two runs share.
nlohmann::ordered_json WithoutTimings(nlohmann::ordered_json j) {
  if (!j.is_object()) return j;
  for (auto it = j.begin(); it != j.end();) {
    if (it.key().find("_ms_") != std::string::npos) {
      it = j.erase(it);
    } else {
      it.value() = WithoutTimings(it.value());
      ++it;
    }
  }
  return j;
}

// A navigation run recorded from the simulator (50 frames of follow_dirt_path with 0.5 m
// drives: it drives, surveys twice with the laser off and the head panned) and replayed: the replay
// drives open loop along the recorded odometry, makes the same decisions and scores the same
// against the world rebuilt from the scenario, so its report equals the live one apart from the
// backend's name and its `replay` section. A replay whose navigation is configured otherwise stops
// where it first decides otherwise, and says so; a replay in another world is refused.
TEST(ReplayTest, ANavigationRecordingReplaysTheLiveRunAndShowsWhereAChangedCoreDiffers) {
  const fs::path scenario = fs::path(ROUGHSCAN_SOURCE_DIR) / "scenarios" / "follow_dirt_path.yaml";
  const fs::path tmp =
      fs::temp_directory_path() / ("roughscan_replay_nav_" + std::to_string(::getpid()));
  fs::remove_all(tmp);
  const std::vector<app::ScenarioOverride> live_set = {
      {"frames", "50", "test"},
      {"terrain.size_m", "[6.0, 4.0]", "test"},  // the first 6 m of the path: a quick world
      {"navigation.drive_distance_m", "0.5", "test"},
      {"navigation.run_baseline", "false", "test"}};  // the graph baseline: slow, not needed
  const app::Scenario live_scenario = app::LoadScenario(scenario, live_set);
  ASSERT_EQ(app::RecordScenario(live_scenario, tmp / "rec", "png"), 50);
  std::ifstream live_file(tmp / "rec" / "live" / "report.json");
  const nlohmann::ordered_json live = nlohmann::ordered_json::parse(live_file);
  ASSERT_GE(live["navigation"]["surveys"].get<int>(), 1);  // it surveyed: pan/tilt and laser off

  app::RunOptions o;
  o.figures = false;
  o.progress = false;
  o.summary = nullptr;
  o.warnings = nullptr;
  std::vector<app::ScenarioOverride> play_set = live_set;
  play_set.push_back({"backend", "replay:" + (tmp / "rec").string(), "test"});
  o.out_dir = tmp / "replay";
  const app::RunOutcome replay = app::RunNavigation(app::LoadScenario(scenario, play_set), o);
  EXPECT_EQ(replay.report["replay"]["diverged"], false);
  EXPECT_EQ(replay.report["replay"]["frames_replayed"], 50);
  for (const char* section : {"navigation", "survey", "roughness", "frames"})
    EXPECT_EQ(WithoutTimings(replay.report[section]), WithoutTimings(live[section])) << section;

  // Surveys after shorter drives: the replay stops at the first survey the recorded run did
  // not make, with one warning naming the frame.
  play_set.push_back({"navigation.drive_distance_m", "0.3", "test"});  // the last one wins
  o.out_dir = tmp / "changed";
  const app::RunOutcome changed = app::RunNavigation(app::LoadScenario(scenario, play_set), o);
  EXPECT_EQ(changed.report["replay"]["diverged"], true);
  const std::int64_t at = changed.report["replay"]["diverged_at_frame"].get<std::int64_t>();
  EXPECT_GT(at, 0);
  EXPECT_LT(at, 50);
  EXPECT_EQ(changed.report["replay"]["frames_replayed"], at);
  int warnings = 0;
  for (const auto& w : changed.report["warnings"])
    warnings += w["code"] == "replay_diverged" ? 1 : 0;
  EXPECT_EQ(warnings, 1);

  // Another seed draws another terrain: refused, naming the fingerprints.
  play_set.pop_back();
  play_set.push_back({"seed", "2", "test"});
  o.out_dir = tmp / "other_world";
  try {
    app::RunNavigation(app::LoadScenario(scenario, play_set), o);
    ADD_FAILURE() << "a replay in another world was not refused";
  } catch (const app::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("is not the one recording"), std::string::npos)
        << e.what();
  }
  fs::remove_all(tmp);
}

TEST(ReplayTest, MissingRecordingIsBadInput) {
  const fs::path scenario = fs::path(ROUGHSCAN_SOURCE_DIR) / "scenarios" / "quickstart.yaml";
  const app::Scenario s = app::LoadScenario(scenario, Small("replay:/nonexistent/rec"));
  try {
    RunQuiet(s, fs::temp_directory_path() / "roughscan_replay_missing");
    FAIL();
  } catch (const app::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/rec: no such recording directory"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace roughscan::hw
