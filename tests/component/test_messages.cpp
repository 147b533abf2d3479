#include <gtest/gtest.h>

#include <iostream>

#include "sngnn2d/component/config.hpp"
#include "sngnn2d/component/messages.hpp"
#include "sngnn2d/errors.hpp"

namespace sngnn2d::component {
namespace {

TEST(Messages, IdentityPoseKeepsTheRobotFrame) {
  Scene s;
  s.humans = {{1, 1.0, 2.0, 0.5, 0.1, -0.2}};
  s.objects = {{2, -1.0, 0.5, 1.0}};
  s.room = {{-3, -3}, {3, -3}, {3, 3}};
  s.interactions = {{1, 2}};
  msg::KeyedScene_ m;
  sceneToMsg(s, m);
  const SceneInput in = sceneFromMsg(m);
  ASSERT_EQ(in.scene.humans.size(), 1u);
  EXPECT_DOUBLE_EQ(in.scene.humans[0].x, 1.0);
  EXPECT_DOUBLE_EQ(in.scene.humans[0].y, 2.0);
  EXPECT_DOUBLE_EQ(in.scene.humans[0].yaw, 0.5);
  EXPECT_DOUBLE_EQ(in.scene.humans[0].vy, -0.2);
  EXPECT_DOUBLE_EQ(in.scene.objects[0].yaw, 1.0);
  EXPECT_EQ(in.scene.room.size(), 3u);
  EXPECT_EQ(in.scene.interactions[0].b, 2);
}

TEST(Messages, WorldPoseIsAppliedAsREP103) {
  // Robot at (2, 1) facing +y; a human at world (2, 3) facing -y is 2 m ahead facing the robot.
  msg::Scene_ m;
  m.robot_pose().position().x(2.0);
  m.robot_pose().position().y(1.0);
  m.robot_pose().orientation(quaternionFromYaw(M_PI / 2));
  msg::Human_ h;
  h.id(1);
  h.x(2.0);
  h.y(3.0);
  h.yaw(-M_PI / 2);
  h.vx(0.0);
  h.vy(-1.0);  // walking towards the robot
  m.humans().push_back(h);
  geo::Point32_ p;
  p.x(3.0f);  // 1 m to the robot's right
  p.y(1.0f);
  m.walls().points().push_back(p);
  const SceneInput in = sceneFromMsg(m);
  EXPECT_NEAR(in.robot_pose.yaw, M_PI / 2, 1e-12);
  EXPECT_NEAR(in.scene.humans[0].x, 2.0, 1e-12);
  EXPECT_NEAR(in.scene.humans[0].y, 0.0, 1e-12);
  EXPECT_NEAR(std::abs(in.scene.humans[0].yaw), M_PI, 1e-12);
  EXPECT_NEAR(in.scene.humans[0].vx, -1.0, 1e-12);
  EXPECT_NEAR(in.scene.humans[0].vy, 0.0, 1e-12);
  EXPECT_NEAR(in.scene.room[0].x(), 0.0, 1e-6);
  EXPECT_NEAR(in.scene.room[0].y(), -1.0, 1e-6);
}

TEST(Messages, BadPosesAreRejectedWithTheField) {
  msg::Scene_ m;
  m.robot_pose().orientation(quaternionFromYaw(0.0));
  m.robot_pose().position().x(std::numeric_limits<double>::infinity());
  try {
    sceneFromMsg(m);
    FAIL();
  } catch (const InvalidSceneError& e) {
    EXPECT_NE(std::string(e.what()).find("robot_pose.position.x = inf"), std::string::npos);
  }
  m.robot_pose().position().x(0.0);
  m.robot_pose().orientation().w(0.0);  // all zero: IDL's default, not ROS 2's identity
  EXPECT_THROW(sceneFromMsg(m), InvalidSceneError);
  geo::Quaternion_ tilted;
  tilted.x(std::sin(0.2));
  tilted.w(std::cos(0.2));
  m.robot_pose().orientation(tilted);
  EXPECT_THROW(sceneFromMsg(m), InvalidSceneError);
}

// Sizes are checked against the limits before anything is converted; the message names the field,
// the count and the limit.
TEST(Messages, OversizedSequencesAreRejectedBeforeConversion) {
  auto errorOf = [](const msg::KeyedScene_& m, const SceneLimits& limits) {
    try {
      sceneFromMsg(m, limits);
    } catch (const InvalidSceneError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  SceneLimits limits;
  limits.max_humans = 2;
  limits.max_room_points = 3;
  msg::KeyedScene_ m;
  m.robot_pose().orientation(quaternionFromYaw(0.0));
  m.humans(std::vector<msg::Human_>(3));
  EXPECT_EQ(errorOf(m, limits), "sceneFromMsg: humans has 3 entries, more than max_humans = 2");
  m.humans({});
  m.walls().points(std::vector<geo::Point32_>(4));
  EXPECT_EQ(errorOf(m, limits),
            "sceneFromMsg: walls.points has 4 points, more than max_room_points = 3");
  m.walls().points({});
  m.header().frame_id(std::string(kMaxFrameIdLength + 1, 'f'));
  EXPECT_NE(errorOf(m, limits).find("header.frame_id has 257 bytes"), std::string::npos);
  m.header().frame_id("map");
  EXPECT_EQ(errorOf(m, limits), "");
}

// The key hash of a keyed sample depends on its key only: zero-padded to 16 bytes (RTPS 9.6.3.8),
// whatever was hashed before (fastddsgen 2.3's generated getKey leaves the previous key's tail).
std::vector<unsigned> bytesOf(const eprosima::fastrtps::rtps::InstanceHandle_t& h) {
  std::vector<unsigned> v;
  for (std::size_t i = 0; i < 16; ++i) v.push_back(h.value[i]);
  return v;
}

TEST(Messages, KeyHashIsZeroPaddedWhateverCameBefore) {
  KeyedCostMapPubSubType type;
  auto hashOf = [&](const std::string& robot) {
    msg::KeyedCostMap_ m;
    m.robot_id(robot);
    eprosima::fastrtps::rtps::InstanceHandle_t handle;
    EXPECT_TRUE(type.getKey(&m, &handle, false));
    return bytesOf(handle);
  };
  const auto fresh = hashOf("r1");
  // CDR big endian: length 3 (with the terminating zero), 'r', '1', '\0', then zeros.
  EXPECT_EQ(fresh, (std::vector<unsigned>{0, 0, 0, 3, 'r', '1', 0, 0, 0, 0, 0, 0, 0, 0, 0, 0}));
  hashOf("robot_long1");
  EXPECT_EQ(hashOf("r1"), fresh);
  msg::KeyedScene_PubSubType generated;  // what the generated code does, for the record
  msg::KeyedScene_ s;
  s.robot_id("robot_long1");
  eprosima::fastrtps::rtps::InstanceHandle_t h;
  generated.getKey(&s, &h, false);
  s.robot_id("r1");
  generated.getKey(&s, &h, false);
  KeyedScenePubSubType fixed;
  eprosima::fastrtps::rtps::InstanceHandle_t g;
  fixed.getKey(&s, &g, false);
  EXPECT_EQ(bytesOf(g), fresh);
  EXPECT_NE(bytesOf(h), fresh) << "fastddsgen's getKey is fixed: keyed_types.hpp may go";
}

// The largest scene the default limits accept, on the wire: what the UDP socket buffers of the
// shipped profiles are sized from (qos/sngnn2d_qos.xml, docs/qos.md). It fits one UDP datagram, so
// a valid scene is never fragmented.
TEST(Messages, LargestValidSceneFitsOneDatagram) {
  const SceneLimits limits;
  msg::Scene_ m;
  m.header().frame_id(std::string(kMaxFrameIdLength, 'f'));
  m.robot_id(std::string(kMaxRobotIdLength, 'r'));
  m.robot_pose().orientation(quaternionFromYaw(0.0));
  m.humans(std::vector<msg::Human_>(limits.max_humans));
  m.objects(std::vector<msg::Object_>(limits.max_objects));
  m.walls().points(std::vector<geo::Point32_>(limits.max_room_points));
  m.interactions(std::vector<msg::Interaction_>(limits.max_interactions));
  ScenePubSubType type;
  const std::uint32_t bytes = type.getSerializedSizeProvider(&m)();
  std::cout << "largest valid Scene_ under the default limits: " << bytes << " bytes\n";
  EXPECT_LT(bytes, 64000u) << "a valid scene no longer fits one UDP datagram: resize the socket "
                              "buffers in qos/sngnn2d_qos.xml and docs/qos.md";
  EXPECT_GT(bytes, 10000u);
}

// A payload in another data representation than XCDR1 is counted as a mismatch (with its
// identifier), a truncated XCDR1 one as undecodable; neither throws, both are refused.
TEST(Messages, WireTypeCountsRepresentationMismatchesAndUndecodablePayloads) {
  ScenePubSubType type;
  msg::Scene_ m;
  m.robot_id("r1");
  m.humans(std::vector<msg::Human_>(3));
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&m)());
  ASSERT_TRUE(type.serialize(&m, &payload));
  msg::Scene_ out;
  ASSERT_TRUE(type.deserialize(&payload, &out));
  EXPECT_EQ(out.humans().size(), 3u);
  EXPECT_EQ(type.representation_mismatch.load(), 0u);
  EXPECT_EQ(type.undecodable.load(), 0u);

  payload.data[1] = 0x09;  // D_CDR2_LE: what an appendable type from Cyclone's idlc sends
  EXPECT_FALSE(type.deserialize(&payload, &out));
  EXPECT_EQ(type.representation_mismatch.load(), 1u);
  EXPECT_EQ(type.last_representation.load(), 0x0009);
  EXPECT_EQ(wireRepresentationName(type.last_representation),
            "XCDR2 delimited, little endian (0x0009)");

  payload.data[1] = 0x01;
  payload.length = 12;  // XCDR1, but cut inside the header
  EXPECT_FALSE(type.deserialize(&payload, &out));
  EXPECT_EQ(type.undecodable.load(), 1u);
  EXPECT_EQ(type.representation_mismatch.load(), 1u);
  EXPECT_EQ(wireRepresentationName(0x0001), "XCDR1 plain CDR, little endian (0x0001)");
  EXPECT_EQ(wireRepresentationName(0x0042), "unknown representation (0x0042)");
}

TEST(Messages, CostMapRoundTripKeepsTheCellOrder) {
  MapF cost(kMapSize, kMapSize);
  for (int r = 0; r < kMapSize; ++r) {
    for (int c = 0; c < kMapSize; ++c)
      cost(r, c) = static_cast<float>(r * kMapSize + c) / kMapCells;
  }
  SceneInput in;
  in.robot_id = std::string(1, 'r');  // (GCC 12 -Wrestrict misfires on = "r")
  in.stamp.sec(12);
  in.stamp.nanosec(34);
  in.robot_pose_msg.orientation(quaternionFromYaw(0.0));
  msg::KeyedCostMap_ m;
  const ModelHeader model;
  const std::string frame("base_link");
  fillCostMap(in, cost, model, MapMeta{1.0, 2.0, 3.0}, frame, m);
  EXPECT_EQ(m.cost()[5 * kMapSize + 7], cost(5, 7));  // value (r, c) at r * 73 + c
  EXPECT_EQ(m.header().stamp().sec(), 12);
  EXPECT_EQ(m.timing().inference_us(), 2.0);
  EXPECT_EQ(costFromMsg(m), cost);
  m.cost().pop_back();
  EXPECT_THROW(costFromMsg(m), std::invalid_argument);
}

}  // namespace
}  // namespace sngnn2d::component
