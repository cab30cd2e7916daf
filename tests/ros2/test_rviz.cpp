// config/berth.rviz: parses as YAML, fixed frame map, and shows the Berth topics with QoS that
// matches their publishers (/scan best effort).
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <map>
#include <string>

TEST(Ros2Rviz, ConfigShowsBerthTopicsInMapFrame) {
  const YAML::Node root = YAML::LoadFile(std::string(BERTH_CONFIG_DIR) + "/berth.rviz");
  const YAML::Node vm = root["Visualization Manager"];
  ASSERT_TRUE(vm);
  EXPECT_EQ(vm["Global Options"]["Fixed Frame"].as<std::string>(), "map");
  std::map<std::string, std::pair<std::string, std::string>> shown;  // topic -> (class, reliability)
  bool tf = false;
  for (const auto& d : vm["Displays"]) {
    const auto cls = d["Class"].as<std::string>();
    tf = tf || cls == "rviz_default_plugins/TF";
    if (d["Topic"]) {
      shown[d["Topic"]["Value"].as<std::string>()] = {cls, d["Topic"]["Reliability Policy"].as<std::string>()};
    }
  }
  EXPECT_TRUE(tf);
  const std::map<std::string, std::pair<std::string, std::string>> want = {
      {"/scan", {"rviz_default_plugins/LaserScan", "Best Effort"}},
      {"/dock/markers", {"rviz_default_plugins/MarkerArray", "Reliable"}},
      {"/mppi/rollouts", {"rviz_default_plugins/MarkerArray", "Reliable"}},
      {"/mppi/path", {"rviz_default_plugins/Path", "Reliable"}},
      {"/odom", {"rviz_default_plugins/Odometry", "Reliable"}},
  };
  EXPECT_EQ(shown, want);
}
