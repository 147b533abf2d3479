#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>

#include "sngnn2d/component/config.hpp"
#include "sngnn2d/component/qos.hpp"
#include "sngnn2d/errors.hpp"

namespace sngnn2d::component {
namespace {

namespace fs = std::filesystem;

// Files in a folder of this process, removed at exit.
fs::path writeFile(const std::string& name, const std::string& text) {
  static const fs::path dir = [] {
    auto d = fs::temp_directory_path() / ("sngnn2d_config_test_" + std::to_string(::getpid()));
    fs::create_directories(d);
    std::atexit([] {
      std::error_code ec;
      fs::remove_all(
          fs::temp_directory_path() / ("sngnn2d_config_test_" + std::to_string(::getpid())), ec);
    });
    return d;
  }();
  const auto path = dir / name;
  std::ofstream(path) << text;
  return path;
}

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(Config, DefaultsAreValid) {
  ComponentConfig c;
  EXPECT_NO_THROW(validate(c));
  NodeConfig n;
  EXPECT_NE(errorOf([&] { validate(n); }).find("no model"), std::string::npos);
}

TEST(Config, YamlOverridesAndResolvesPathsAgainstTheFile) {
  const auto file = writeFile("node.yaml", R"(
model: models/m.model
rollout: true
domain: 17
qos_files: [profiles.xml]
threads: 3
max_robots: 8
max_robot_ids: 100
scene_expiry_s: 0.25
ros2_namespaces: [robot1, /fleet/robot2/]
topics: {scene: my/scene}
qos: {costmap_writer: sngnn2d_latched}
outputs: {ros2_costmap_raw: true, status: false}
limits: {max_humans: 100}
)");
  NodeConfig n;
  loadYamlConfig(file, n);
  EXPECT_EQ(n.model, file.parent_path() / "models/m.model");
  EXPECT_TRUE(n.rollout);
  EXPECT_EQ(n.domain_id, 17);
  ASSERT_EQ(n.qos_files.size(), 1u);
  EXPECT_EQ(n.qos_files[0], file.parent_path() / "profiles.xml");
  EXPECT_EQ(n.component.threads, 3);
  EXPECT_EQ(n.component.max_robots, 8);
  EXPECT_EQ(n.component.max_robot_ids, 100);
  EXPECT_DOUBLE_EQ(n.component.scene_expiry_s, 0.25);
  EXPECT_EQ(n.component.ros2_namespaces.size(), 2u);
  EXPECT_EQ(n.component.topics.scene, "my/scene");
  EXPECT_EQ(n.component.topics.costmap, "sngnn2d/costmap");  // untouched
  EXPECT_EQ(n.component.qos.costmap_writer, "sngnn2d_latched");
  EXPECT_TRUE(n.component.outputs.ros2_costmap_raw);
  EXPECT_FALSE(n.component.outputs.status);
  EXPECT_EQ(n.component.limits.max_humans, 100u);
  EXPECT_NO_THROW(validate(n.component));
}

TEST(Config, YamlErrorsNameTheKey) {
  NodeConfig n;
  EXPECT_NE(errorOf([&] {
              loadYamlConfig(writeFile("typo.yaml", "treads: 2\n"), n);
            }).find("unknown key 'treads'"),
            std::string::npos);
  EXPECT_NE(errorOf([&] {
              loadYamlConfig(writeFile("type.yaml", "threads: many\n"), n);
            }).find("'threads'"),
            std::string::npos);
  EXPECT_NE(errorOf([&] {
              loadYamlConfig(writeFile("nested.yaml", "outputs: {stauts: 1}\n"), n);
            }).find("outputs.stauts"),
            std::string::npos);
  EXPECT_NE(errorOf([&] { loadYamlConfig("/nonexistent/x.yaml", n); }).find("cannot open"),
            std::string::npos);
}

TEST(Config, ValidationNamesFieldAndRule) {
  ComponentConfig c;
  c.threads = 0;
  EXPECT_NE(errorOf([&] { validate(c); }).find("threads = 0"), std::string::npos);
  c = {};
  c.limits.max_abs_coordinate_m = 1e6;  // a room of 1e6 m would be millions of wall nodes
  EXPECT_NE(errorOf([&] { validate(c); }).find("must be in (0, 1000]"), std::string::npos);
  c = {};
  c.max_robots = 0;
  EXPECT_NE(errorOf([&] { validate(c); }).find("max_robots = 0 must be in [1, 4096]"),
            std::string::npos);
  c = {};
  c.max_robots = 10;
  c.max_robot_ids = 5;
  EXPECT_NE(errorOf([&] { validate(c); }).find("max_robot_ids = 5 must be in [max_robots = 10"),
            std::string::npos);
  c = {};
  c.ros2_namespaces = {"1robot"};
  EXPECT_NE(errorOf([&] { validate(c); }).find("'1robot'"), std::string::npos);
  c = {};
  c.ros2_namespaces = {"a", "/a"};
  EXPECT_NE(errorOf([&] { validate(c); }).find("twice"), std::string::npos);
  c = {};
  c.native_input = false;
  EXPECT_NE(errorOf([&] { validate(c); }).find("no input"), std::string::npos);
  c = {};
  c.scene_expiry_s = -1;
  EXPECT_NE(errorOf([&] { validate(c); }).find("scene_expiry_s"), std::string::npos);
  c = {};
  c.topics.costmap = "bad topic";
  EXPECT_NE(errorOf([&] { validate(c); }).find("topics.costmap"), std::string::npos);
}

TEST(Config, Ros2TopicNames) {
  EXPECT_EQ(normaliseNamespace("/fleet/robot2/"), "fleet/robot2");
  EXPECT_EQ(ros2TopicName("/robot1", "scene"), "rt/robot1/scene");
  // As ROS 2 resolves names: relative to the namespace, or absolute with a leading '/'.
  EXPECT_EQ(resolveRos2Topic("robot1", "people"), "rt/robot1/people");
  EXPECT_EQ(resolveRos2Topic("robot1", "/map"), "rt/map");
  EXPECT_EQ(resolveRos2Topic("fleet/robot2", "tf"), "rt/fleet/robot2/tf");
  EXPECT_EQ(resolveRos2Topic("fleet/robot2", "/tf_static"), "rt/tf_static");
}

// The ros2_inputs block: defaults, a per-namespace override on top of the block's values, paths
// relative to the file, and errors naming the key.
TEST(Config, Ros2InputsFromYaml) {
  writeFile("objects.yaml", "- {id: 50, x: 1.0, y: 2.0, yaw: 0.0, kind: table}\n");
  NodeConfig n;
  loadYamlConfig(writeFile("inputs.yaml",
                           "ros2_namespaces: [robot1, robot2]\n"
                           "ros2_inputs:\n"
                           "  enabled: true\n"
                           "  fixed_frame: odom\n"
                           "  objects: objects.yaml\n"
                           "  max_input_age_s: 0.3\n"
                           "  namespaces:\n"
                           "    robot2: {tf_topic: tf, tf_static_topic: tf_static}\n"),
                 n);
  const ComponentConfig& c = n.component;
  EXPECT_NO_THROW(validate(c));
  EXPECT_TRUE(c.ros2InputsFor("robot1").enabled);
  EXPECT_EQ(c.ros2InputsFor("robot1").fixed_frame, "odom");
  EXPECT_EQ(c.ros2InputsFor("robot1").tf_topic, "/tf");
  EXPECT_EQ(c.ros2InputsFor("robot1").base_frame, "base_link");
  EXPECT_EQ(c.ros2InputsFor("robot1").interactions, "none");
  EXPECT_EQ(c.ros2InputsFor("robot2").tf_topic, "tf");       // the override
  EXPECT_EQ(c.ros2InputsFor("robot2").fixed_frame, "odom");  // the block's value under it
  EXPECT_DOUBLE_EQ(c.ros2InputsFor("robot2").max_input_age_s, 0.3);
  EXPECT_EQ(c.ros2InputsFor("robot1").objects_file.filename(), "objects.yaml");
  EXPECT_TRUE(c.ros2InputsFor("robot1").objects_file.is_absolute());

  NodeConfig bad;
  EXPECT_NE(errorOf([&] {
              loadYamlConfig(writeFile("typo_in.yaml", "ros2_inputs: {fixd_frame: map}\n"), bad);
            }).find("ros2_inputs.fixd_frame"),
            std::string::npos);
  ComponentConfig v;
  v.ros2_inputs.enabled = true;
  v.ros2_inputs.base_frame = "/base_link";
  EXPECT_NE(errorOf([&] { validate(v); }).find("ros2_inputs.base_frame = '/base_link'"),
            std::string::npos);
  v = {};
  v.ros2_inputs.interactions = "guess";
  EXPECT_NE(errorOf([&] { validate(v); }).find("must be detect or none"), std::string::npos);
  v = {};
  v.ros2_inputs.people_topic = "people/";
  EXPECT_NE(errorOf([&] { validate(v); }).find("people_topic"), std::string::npos);
  v = {};
  v.ros2_inputs_by_namespace["ghost"] = {};
  EXPECT_NE(errorOf([&] { validate(v); }).find("not in ros2_namespaces"), std::string::npos);
}

TEST(Qos, ShippedProfilesAllLoad) {
  const fs::path file = fs::path(SNGNN2D_SOURCE_DIR) / "qos" / "sngnn2d_qos.xml";
  ASSERT_NO_THROW(loadQosFile(file));
  QosProfileNames defaults;
  EXPECT_NO_THROW(requireProfiles(defaults, true, {file}));
  for (const char* p :
       {"sngnn2d_realtime", "sngnn2d_reliable", "sngnn2d_latched", "sngnn2d_ros2_default",
        "sngnn2d_ros2_sensor_data", "sngnn2d_ros2_transient_local"}) {
    EXPECT_TRUE(profileExists(ProfileKind::DataWriter, p)) << p;
    EXPECT_TRUE(profileExists(ProfileKind::DataReader, p)) << p;
  }
  EXPECT_TRUE(profileExists(ProfileKind::Participant, "sngnn2d_participant_localhost"));
}

TEST(Qos, MissingProfileIsNamedWithItsRole) {
  const fs::path file = fs::path(SNGNN2D_SOURCE_DIR) / "qos" / "sngnn2d_qos.xml";
  loadQosFile(file);
  QosProfileNames names;
  names.scene_reader = "sngnn2d_realtme";
  const std::string e = errorOf([&] { requireProfiles(names, true, {file}); });
  EXPECT_NE(e.find("'sngnn2d_realtme' (qos.scene_reader)"), std::string::npos) << e;
  EXPECT_NE(e.find("sngnn2d_realtime"), std::string::npos) << "lists what the file defines";
}

TEST(Qos, AFileWithATypoIsRejectedWhole) {
  const auto bad = writeFile("typo.xml", R"(<?xml version="1.0" encoding="UTF-8" ?>
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <data_writer profile_name="typo_good">
      <qos><reliability><kind>RELIABLE</kind></reliability></qos>
    </data_writer>
    <data_writer profile_name="typo_bad">
      <qos><reliability><kind>RELIABEL</kind></reliability></qos>
    </data_writer>
  </profiles>
</dds>
)");
  EXPECT_NE(errorOf([&] { loadQosFile(bad); }).find("rejected"), std::string::npos);
  // Nothing from it is loaded, not even the good profile.
  EXPECT_FALSE(profileExists(ProfileKind::DataWriter, "typo_good"));
  EXPECT_NE(errorOf([&] { loadQosFile("/nonexistent.xml"); }).find("not found"), std::string::npos);
}

}  // namespace
}  // namespace sngnn2d::component
