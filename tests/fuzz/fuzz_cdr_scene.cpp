// fuzz_cdr_scene: a Scene sample as it arrives from the wire, then the node's conversion and
// validation.
//
// The bytes are a serialized payload as on the wire (4-byte encapsulation header, then CDR). They
// are deserialized by both type supports the node registers (KeyedScene_ for the native topic,
// Scene_ for the ROS 2 topics: one field layout, the generated deserialize in both), converted by
// sngnn2d::component::sceneFromMsg and validated by checkScene, as the node's scene listener does.
// Allowed: deserialize() returning false (any Fast CDR exception, caught by the node's type
// supports, keyed_types.hpp; the generated code let BadParamException through, README.md),
// InvalidSceneError from sceneFromMsg, a message from checkScene. A bug: any other exception, a
// sanitizer report, a leak, an allocation beyond -malloc_limit_mb, a hang, or one of these
// properties failing:
//  - the two types agree: both deserialize or neither, to the same content, and their
//    conversions agree (same scene, or the same error);
//  - serialize(deserialize(bytes)) is a fixed point: deserializing and serializing it again
//    gives the same bytes;
//  - the key hash (component::KeyedScenePubSubType, what the node registers) is the robot_id's
//    zero-padded CDR string (RTPS 9.6.3.8), independent of the keys hashed before;
//  - checkScene and validateScene agree on the converted scene.
#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>
#include <fastdds/rtps/common/InstanceHandle.h>
#include <fastdds/rtps/common/SerializedPayload.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "fuzz_common.hpp"
#include "sngnn2d/component/keyed_types.hpp"
#include "sngnn2d/component/messages.hpp"
#include "sngnn2d/errors.hpp"
#include "sngnn2d/scene.hpp"
#include "sngnn2d/validate.hpp"

namespace sngnn2d::fuzz {
namespace {

namespace msg = ::sngnn2d_msgs::msg::dds_;
using Payload = eprosima::fastrtps::rtps::SerializedPayload_t;

/// One type support per type for the whole run, as a participant registers it once: the ones the
/// node registers (the keyed one with its own getKey, keyed_types.hpp).
component::ScenePubSubType& sceneType() {
  static component::ScenePubSubType type;
  return type;
}
component::KeyedScenePubSubType& keyedType() {
  static component::KeyedScenePubSubType type;
  return type;
}

/// The key hash of a keyed sample is its robot_id as RTPS 9.6.3.8 has it (big-endian CDR string,
/// zero-padded to 16 bytes), whatever was hashed before: a fresh sample with only that robot_id,
/// hashed after a longer id, gives the same handle.
void checkKey(msg::KeyedScene_& sample) {
  using eprosima::fastrtps::rtps::InstanceHandle_t;
  InstanceHandle_t handle;
  SNGNN2D_FUZZ_CHECK(keyedType().getKey(&sample, &handle, false), "getKey failed");
  const std::string id = sample.robot_id().to_string();
  std::array<std::uint8_t, 16> expected{};
  const auto len = static_cast<std::uint32_t>(id.size() + 1);
  for (int k = 0; k < 4; ++k) expected[k] = static_cast<std::uint8_t>(len >> (8 * (3 - k)));
  std::memcpy(expected.data() + 4, id.data(), id.size());
  SNGNN2D_FUZZ_CHECK(std::memcmp(handle.value, expected.data(), 16) == 0,
                     "key hash of robot_id '" + id + "' is not its zero-padded CDR string");
  msg::KeyedScene_ longer;
  longer.robot_id("robot_long1");
  InstanceHandle_t other;
  keyedType().getKey(&longer, &other, false);
  msg::KeyedScene_ fresh;
  fresh.robot_id(sample.robot_id());
  InstanceHandle_t again;
  keyedType().getKey(&fresh, &again, false);
  SNGNN2D_FUZZ_CHECK(again == handle, "the key hash of '" + id + "' depends on what came before");
}

/// What deserializing gave: a sample, or nothing (deserialize returned false).
template <typename Msg>
struct Received {
  std::optional<Msg> sample;
};

template <typename Msg, typename Type>
Received<Msg> receive(Type& type, const std::uint8_t* data, std::size_t size) {
  Payload payload(static_cast<std::uint32_t>(size));
  if (size > 0) std::memcpy(payload.data, data, size);
  payload.length = static_cast<std::uint32_t>(size);
  Received<Msg> out;
  Msg sample;
  try {
    if (type.deserialize(&payload, &sample)) out.sample = std::move(sample);
  } catch (const std::exception& e) {
    // The generated code let BadParamException (an unknown encapsulation kind) out; the node's
    // type supports (keyed_types.hpp) must not let anything out.
    failUnexpected(__FILE__, __LINE__, "PubSubType::deserialize", e);
  }
  return out;
}

template <typename Msg, typename Type>
Bytes serialize(Type& type, Msg& sample) {
  Payload payload(type.getSerializedSizeProvider(&sample)());
  bool ok = false;
  try {
    ok = type.serialize(&sample, &payload);
  } catch (const std::exception& e) {
    failUnexpected(__FILE__, __LINE__, "PubSubType::serialize", e);
  }
  SNGNN2D_FUZZ_CHECK(ok, "serialize failed in a payload of its own serialized size");
  return Bytes(payload.data, payload.data + payload.length);
}

/// serialize(sample) read back and serialized again gives the same bytes.
template <typename Msg, typename Type>
Bytes checkFixedPoint(Type& type, Msg& sample) {
  const Bytes once = serialize(type, sample);
  Received<Msg> back = receive<Msg>(type, once.data(), once.size());
  SNGNN2D_FUZZ_CHECK(back.sample.has_value(), "a serialized sample does not deserialize");
  SNGNN2D_FUZZ_CHECK(serialize(type, *back.sample) == once, "serialization is not a fixed point");
  return once;
}

bool sameBits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

bool sameScene(const Scene& a, const Scene& b) {
  if (a.identifier != b.identifier || a.humans.size() != b.humans.size() ||
      a.objects.size() != b.objects.size() || a.room.size() != b.room.size() ||
      a.interactions.size() != b.interactions.size()) {
    return false;
  }
  for (std::size_t i = 0; i < a.humans.size(); ++i) {
    const Human &p = a.humans[i], &q = b.humans[i];
    if (p.id != q.id || !sameBits(p.x, q.x) || !sameBits(p.y, q.y) || !sameBits(p.yaw, q.yaw) ||
        !sameBits(p.vx, q.vx) || !sameBits(p.vy, q.vy)) {
      return false;
    }
  }
  for (std::size_t i = 0; i < a.objects.size(); ++i) {
    const Object &p = a.objects[i], &q = b.objects[i];
    if (p.id != q.id || !sameBits(p.x, q.x) || !sameBits(p.y, q.y) || !sameBits(p.yaw, q.yaw)) {
      return false;
    }
  }
  for (std::size_t i = 0; i < a.room.size(); ++i) {
    if (!sameBits(a.room[i].x(), b.room[i].x()) || !sameBits(a.room[i].y(), b.room[i].y())) {
      return false;
    }
  }
  for (std::size_t i = 0; i < a.interactions.size(); ++i) {
    if (a.interactions[i].a != b.interactions[i].a || a.interactions[i].b != b.interactions[i].b) {
      return false;
    }
  }
  return true;
}

/// sceneFromMsg's result: the converted input, or its error text.
struct Converted {
  std::optional<component::SceneInput> input;
  std::string error;
};

template <typename Msg>
Converted convert(const Msg& sample) {
  Converted out;
  try {
    out.input = component::sceneFromMsg(sample);
  } catch (const InvalidSceneError& e) {
    out.error = e.what();
    note(out.error);
    SNGNN2D_FUZZ_CHECK(out.error.rfind("sceneFromMsg: ", 0) == 0,
                       "error text \"" + out.error + "\" does not name sceneFromMsg");
  } catch (const std::exception& e) {
    failUnexpected(__FILE__, __LINE__, "sceneFromMsg", e);
  }
  return out;
}

void checkValidation(const Scene& scene) {
  const std::optional<std::string> checked = checkScene(scene);
  note(checked.value_or("valid scene"));
  bool threw = false;
  try {
    validateScene(scene);
  } catch (const InvalidSceneError&) {
    threw = true;
  } catch (const std::exception& e) {
    failUnexpected(__FILE__, __LINE__, "validateScene", e);
  }
  SNGNN2D_FUZZ_CHECK(checked.has_value() == threw,
                     "checkScene says \"" + checked.value_or("valid") + "\", validateScene " +
                         (threw ? "threw" : "accepted"));
}

}  // namespace
}  // namespace sngnn2d::fuzz

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace sngnn2d;
  using namespace sngnn2d::fuzz;
  if (size > (1u << 24)) return 0;  // beyond any payload libFuzzer is run with here

  Received<msg::KeyedScene_> keyed = receive<msg::KeyedScene_>(keyedType(), data, size);
  Received<msg::Scene_> plain = receive<msg::Scene_>(sceneType(), data, size);
  if (!keyed.sample) note("deserialize: false");
  SNGNN2D_FUZZ_CHECK(keyed.sample.has_value() == plain.sample.has_value(),
                     "KeyedScene_ and Scene_ (one layout) disagree on whether the bytes are one");
  if (!keyed.sample) return 0;

  const Bytes keyed_bytes = checkFixedPoint(keyedType(), *keyed.sample);
  const Bytes plain_bytes = checkFixedPoint(sceneType(), *plain.sample);
  SNGNN2D_FUZZ_CHECK(keyed_bytes == plain_bytes, "KeyedScene_ and Scene_ read different samples");
  checkKey(*keyed.sample);

  const Converted from_keyed = convert(*keyed.sample);
  const Converted from_plain = convert(*plain.sample);
  SNGNN2D_FUZZ_CHECK(
      from_keyed.input.has_value() == from_plain.input.has_value() &&
          from_keyed.error == from_plain.error,
      "conversions disagree: \"" + from_keyed.error + "\" / \"" + from_plain.error + "\"");
  if (!from_keyed.input) return 0;
  SNGNN2D_FUZZ_CHECK(sameScene(from_keyed.input->scene, from_plain.input->scene),
                     "conversions of one sample differ");
  checkValidation(from_keyed.input->scene);
  return 0;
}

// ---- Seeds --------------------------------------------------------------------------------

namespace sngnn2d::fuzz {
namespace {

using eprosima::fastcdr::Cdr;

msg::Scene_ sample(const Scene& scene, const std::string& robot, const std::string& frame,
                   std::uint32_t seq) {
  msg::Scene_ m;
  component::sceneToMsg(scene, m);
  m.robot_id(robot);
  m.header().frame_id(frame);
  m.header().stamp().sec(1717000000);
  m.header().stamp().nanosec(123456789);
  m.sequence_number(seq);
  return m;
}

/// The wire bytes of `m` in the given byte order (Fast DDS writes little-endian).
Bytes wire(msg::Scene_& m, Cdr::Endianness endianness = Cdr::DEFAULT_ENDIAN) {
  std::vector<char> buffer(msg::Scene_::getCdrSerializedSize(m) + 16);
  eprosima::fastcdr::FastBuffer fast(buffer.data(), buffer.size());
  Cdr cdr(fast, endianness, Cdr::DDS_CDR);
  cdr.serialize_encapsulation();
  m.serialize(cdr);
  return Bytes(buffer.begin(),
               buffer.begin() + static_cast<std::ptrdiff_t>(cdr.getSerializedDataLength()));
}

/// Offset of the humans sequence length in wire(m): encapsulation, header, robot_id, pose.
std::size_t humansOffset(msg::Scene_& m) {
  std::vector<char> buffer(4096);
  eprosima::fastcdr::FastBuffer fast(buffer.data(), buffer.size());
  Cdr cdr(fast, Cdr::DEFAULT_ENDIAN, Cdr::DDS_CDR);
  cdr.serialize_encapsulation();
  cdr << m.header();
  cdr << m.robot_id().to_string();
  cdr << m.robot_pose();
  return cdr.getSerializedDataLength();
}

void putU32(Bytes& b, std::size_t at, std::uint32_t v) {
  for (int k = 0; k < 4; ++k) b[at + k] = static_cast<std::uint8_t>(v >> (8 * k));
}

Scene demoScene() {
  Scene s;
  s.room = {{4.0, 3.5}, {4.0, -3.5}, {-3.0, -3.5}, {-3.0, 3.5}};
  s.humans = {{1, 2.0, 0.6, -1.57, 0.0, 0.0}, {2, 2.0, -0.6, 1.57, 0.3, 0.1}};
  s.objects = {{3, -1.5, 2.5, 0.0}};
  s.interactions = {{1, 2}, {2, 1}, {1, 3}};
  return s;
}

}  // namespace

int makeSeeds(const std::filesystem::path& dir) {
  int n = 0;
  const auto put = [&](const std::string& name, const Bytes& bytes) {
    writeSeed(dir, name + ".cdr", bytes);
    ++n;
  };
  // Samples serialized by the PubSubType, as a writer would send them.
  msg::Scene_ empty = sample(Scene{}, "robot1", "base_link", 1);
  put("empty_scene", serialize(sceneType(), empty));
  msg::Scene_ demo = sample(demoScene(), "r2", "base_link", 42);
  put("demo_scene", serialize(sceneType(), demo));
  msg::KeyedScene_ keyed;
  component::sceneToMsg(demoScene(), keyed);
  keyed.robot_id("robot_abcde");  // 11 characters: the bound
  put("keyed_demo_scene", serialize(keyedType(), keyed));

  msg::Scene_ world = sample(demoScene(), "r3", "map", 7);  // the robot at (2, -1), yaw 0.7
  world.robot_pose().position().x(2.0);
  world.robot_pose().position().y(-1.0);
  world.robot_pose().orientation(component::quaternionFromYaw(0.7));
  put("world_frame", serialize(sceneType(), world));
  put("world_frame_big_endian", wire(world, Cdr::BIG_ENDIANNESS));

  // Rejected by the conversion or the validation.
  msg::Scene_ m = demo;
  m.robot_pose().orientation().w(0.0);
  put("zero_quaternion", serialize(sceneType(), m));
  m = demo;
  m.robot_pose().orientation().x(0.7071);
  m.robot_pose().orientation().w(0.7071);
  put("tilted_quaternion", serialize(sceneType(), m));
  m = demo;
  m.robot_pose().position().x(std::numeric_limits<double>::quiet_NaN());
  put("nan_pose", serialize(sceneType(), m));
  m = demo;
  m.humans()[1].vx(std::numeric_limits<double>::infinity());
  put("inf_velocity", serialize(sceneType(), m));
  m = demo;
  m.robot_pose().position().x(1e308);
  m.humans()[0].x(-1e308);  // finite, but x - pose overflows in the frame change
  put("overflowing_transform", serialize(sceneType(), m));
  m = demo;
  m.interactions()[0].b(99);
  put("dangling_interaction", serialize(sceneType(), m));
  m = demo;
  m.walls().points().resize(2);
  put("two_point_walls", serialize(sceneType(), m));
  {
    Scene crowd;
    for (int k = 0; k < 65; ++k) crowd.humans.push_back({k, 0.1 * k, 0.0, 0.0, 0.0, 0.0});
    m = sample(crowd, "crowd", "base_link", 3);
    put("humans_beyond_limit", serialize(sceneType(), m));
  }
  m = demo;
  m.header().frame_id(std::string(300, 'f'));
  put("long_frame_id", serialize(sceneType(), m));

  // Edited wire bytes: sequence lengths beyond the buffer, bounded strings beyond their bound,
  // other encapsulations, truncations.
  const Bytes base = serialize(sceneType(), demo);
  const std::size_t humans_at = humansOffset(demo);
  const std::size_t remaining = base.size() - humans_at - 4;
  for (const auto& [name, len] : std::vector<std::pair<std::string, std::uint32_t>>{
           {"humans_len_max", 0xffffffffu},
           {"humans_len_int_max", 0x7fffffffu},
           {"humans_len_remaining_plus_1", static_cast<std::uint32_t>(remaining + 1)},
           {"humans_len_remaining", static_cast<std::uint32_t>(remaining)}}) {
    Bytes b = base;
    putU32(b, humans_at, len);
    put(name, b);
  }
  {
    // A sequence length that passes Fast CDR's check (elements <= remaining bytes) in a 4 KB
    // payload: the vector is resized to that many 48-byte Human_ before the data runs out.
    Bytes b = base;
    b.resize(4096, 0);
    putU32(b, humans_at, static_cast<std::uint32_t>(b.size() - humans_at - 4));
    put("humans_len_amplified", b);
  }
  {
    Bytes b = base;  // header.frame_id's length (after encapsulation and stamp)
    putU32(b, 12, 0xfffffff0u);
    put("frame_id_len_huge", b);
  }
  {
    msg::Scene_ long_id = demo;
    std::vector<char> buffer(4096);
    eprosima::fastcdr::FastBuffer fast(buffer.data(), buffer.size());
    Cdr cdr(fast, Cdr::DEFAULT_ENDIAN, Cdr::DDS_CDR);
    cdr.serialize_encapsulation();
    cdr << long_id.header();
    cdr << std::string("robot_id_of_forty_characters_far_beyond");  // string<11> on the wire
    cdr << long_id.robot_pose() << long_id.humans() << long_id.objects() << long_id.walls()
        << long_id.interactions() << long_id.sequence_number();
    put("robot_id_beyond_bound",
        Bytes(buffer.begin(),
              buffer.begin() + static_cast<std::ptrdiff_t>(cdr.getSerializedDataLength())));
  }
  for (const std::uint8_t kind : {0x00, 0x02, 0x03, 0x04, 0x0a, 0xff}) {
    Bytes b = base;
    b[1] = kind;  // CDR_BE, PL_CDR_BE, PL_CDR_LE, then kinds Fast CDR 1 does not know
    char name[32];
    std::snprintf(name, sizeof name, "encapsulation_%02x", kind);
    put(name, b);
  }
  put("truncated_in_pose", Bytes(base.begin(), base.begin() + 40));
  put("truncated_last_byte", Bytes(base.begin(), base.end() - 1));
  put("encapsulation_only", Bytes(base.begin(), base.begin() + 4));
  put("three_bytes", Bytes(base.begin(), base.begin() + 3));
  put("empty", Bytes{});
  return n;
}

}  // namespace sngnn2d::fuzz
