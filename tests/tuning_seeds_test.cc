// Tuning kept apart from evaluation (issue 13): the datasets that tuned the
// default configuration (calibration/tuning/filter_tuning.yaml, tuning) and
// the ones that evaluate it (evaluation) share no seed. Each dataset is a
// replica of the default scenario; its seeds are derived by ReplicaScenario,
// so the check is on the derived seeds themselves, not only on the indices.
#include <gtest/gtest.h>

#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "limbnav/io/yaml_reader.h"
#include "limbnav/sim/scenario.h"

namespace limbnav {
namespace {

const char* kTuningFile =
    LIMBNAV_SOURCE_DIR "/calibration/tuning/filter_tuning.yaml";

std::vector<int> Replicas(const YamlNode& node, const std::string& key) {
  std::vector<int> out;
  for (double v : node.GetDoubleList(key)) {
    EXPECT_EQ(v, static_cast<int>(v)) << key << ": not an integer: " << v;
    out.push_back(static_cast<int>(v));
  }
  return out;
}

// The seeds that make a replica differ from another (sim/scenario.h).
std::map<std::string, uint64_t> ReplicaSeeds(int replica) {
  const Scenario s = ReplicaScenario(DefaultScenario(), replica);
  return {{"attitude", s.attitude.seed},
          {"noise", s.imaging.noise_seed},
          {"roughness", s.imaging.moon.roughness.seed},
          {"knowledge", s.knowledge.seed}};
}

// Every seed value an evaluation replica shares with a tuning replica, as
// "eval N field = tuning M field".
std::vector<std::string> SharedSeeds(const std::vector<int>& tuning,
                                     const std::vector<int>& evaluation) {
  std::map<uint64_t, std::string> used;
  for (int t : tuning) {
    for (const auto& [field, seed] : ReplicaSeeds(t)) {
      used[seed] = "tuning " + std::to_string(t) + " " + field;
    }
  }
  std::vector<std::string> shared;
  for (int e : evaluation) {
    for (const auto& [field, seed] : ReplicaSeeds(e)) {
      auto it = used.find(seed);
      if (it != used.end()) {
        shared.push_back("evaluation " + std::to_string(e) + " " + field +
                         " = " + it->second);
      }
    }
  }
  return shared;
}

TEST(TuningSeeds, TheCheckFindsASharedReplica) {
  // The check itself: replica 2 in both lists shares all four seeds.
  EXPECT_EQ(SharedSeeds({1, 2}, {2, 3}).size(), 4u);
  EXPECT_TRUE(SharedSeeds({1}, {3}).empty());
}

TEST(TuningSeeds, EvaluationDatasetsShareNoSeedWithTheTuning) {
  const YamlNode root = YamlNode::LoadFile(kTuningFile);
  ASSERT_EQ(root.GetString("format"), "limbnav-filter-tuning-1");
  ASSERT_EQ(root.GetString("scenario"), "default");
  const YamlNode tuning = root.Child("tuning");
  const YamlNode evaluation = root.Child("evaluation");
  const std::vector<int> tune = Replicas(tuning, "replicas");
  const std::vector<int> eval = Replicas(evaluation, "replicas");
  // The campaigns of the tuning ran on tuning replicas only.
  for (int r : Replicas(tuning, "campaign_replicas")) {
    EXPECT_TRUE(std::set<int>(tune.begin(), tune.end()).count(r))
        << "tuning campaign replica " << r << " is not listed as tuning";
  }
  // At least ten distinct evaluation datasets (the K).
  EXPECT_GE(std::set<int>(eval.begin(), eval.end()).size(), 10u);
  EXPECT_EQ(std::set<int>(eval.begin(), eval.end()).size(), eval.size())
      << "an evaluation replica is listed twice";
  for (const std::string& s : SharedSeeds(tune, eval)) ADD_FAILURE() << s;
  // The knowledge draws of the evaluation campaigns are not the tuning's.
  EXPECT_NE(tuning.GetUint64("campaign_seed"),
            evaluation.GetUint64("campaign_seed"));
}

}  // namespace
}  // namespace limbnav
