// Tests of engine/src/socnav1.cpp: the SocNav1 -> robot frame conversion (docs/conventions.md),
// the writer, the mirror, the error paths of the parser and the JSON-lines reader, and the real
// SocNav1 data when it is present.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <map>
#include <numbers>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "sngnn2d/errors.hpp"
#include "sngnn2d/scene.hpp"
#include "sngnn2d/socnav1.hpp"
#include "sngnn2d/validate.hpp"

namespace sngnn2d {
namespace {

constexpr double kTol = 1e-9;
constexpr double kPi = std::numbers::pi;

/// Where the SocNav1 JSON-lines files are: $SNGNN2D_SOCNAV1_DIR, else the compile definition.
std::filesystem::path socnav1Dir() {
  if (const char* dir = std::getenv("SNGNN2D_SOCNAV1_DIR"); dir != nullptr && *dir != '\0') {
    return dir;
  }
  return SNGNN2D_SOCNAV1_DIR;
}

/// The ParseError message of parseSocNav1(line) ("" and a test failure if it does not throw one).
std::string parseErrorOf(std::string_view line) {
  try {
    parseSocNav1(line);
  } catch (const ParseError& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected ParseError, got another exception: " << e.what();
    return "";
  }
  ADD_FAILURE() << "expected ParseError, the line parsed";
  return "";
}

/// Expects `message` to contain every one of `parts`.
void expectContains(const std::string& message, const std::vector<std::string>& parts) {
  for (const std::string& part : parts) {
    EXPECT_NE(message.find(part), std::string::npos)
        << "message \"" << message << "\" lacks \"" << part << "\"";
  }
}

/// Expects two scenes to be equal, numbers within `tol`.
void expectScenesNear(const Scene& actual, const Scene& expected, double tol = kTol) {
  EXPECT_EQ(actual.identifier, expected.identifier);
  ASSERT_EQ(actual.score.has_value(), expected.score.has_value());
  if (expected.score) {
    EXPECT_NEAR(*actual.score, *expected.score, tol);
  }
  ASSERT_EQ(actual.humans.size(), expected.humans.size());
  for (std::size_t i = 0; i < expected.humans.size(); ++i) {
    SCOPED_TRACE("humans[" + std::to_string(i) + "]");
    EXPECT_EQ(actual.humans[i].id, expected.humans[i].id);
    EXPECT_NEAR(actual.humans[i].x, expected.humans[i].x, tol);
    EXPECT_NEAR(actual.humans[i].y, expected.humans[i].y, tol);
    EXPECT_NEAR(actual.humans[i].yaw, expected.humans[i].yaw, tol);
    EXPECT_NEAR(actual.humans[i].vx, expected.humans[i].vx, tol);
    EXPECT_NEAR(actual.humans[i].vy, expected.humans[i].vy, tol);
  }
  ASSERT_EQ(actual.objects.size(), expected.objects.size());
  for (std::size_t i = 0; i < expected.objects.size(); ++i) {
    SCOPED_TRACE("objects[" + std::to_string(i) + "]");
    EXPECT_EQ(actual.objects[i].id, expected.objects[i].id);
    EXPECT_NEAR(actual.objects[i].x, expected.objects[i].x, tol);
    EXPECT_NEAR(actual.objects[i].y, expected.objects[i].y, tol);
    EXPECT_NEAR(actual.objects[i].yaw, expected.objects[i].yaw, tol);
  }
  ASSERT_EQ(actual.interactions.size(), expected.interactions.size());
  for (std::size_t i = 0; i < expected.interactions.size(); ++i) {
    EXPECT_EQ(actual.interactions[i].a, expected.interactions[i].a) << "interactions[" << i << "]";
    EXPECT_EQ(actual.interactions[i].b, expected.interactions[i].b) << "interactions[" << i << "]";
  }
  ASSERT_EQ(actual.room.size(), expected.room.size());
  for (std::size_t i = 0; i < expected.room.size(); ++i) {
    EXPECT_NEAR(actual.room[i].x(), expected.room[i].x(), tol) << "room[" << i << "]";
    EXPECT_NEAR(actual.room[i].y(), expected.room[i].y(), tol) << "room[" << i << "]";
  }
}

/// A scene with every kind of content, in the robot frame.
Scene richScene() {
  Scene scene;
  scene.identifier = "01792 B";
  scene.score = 79.0;
  scene.humans = {{1, 1.8, 0.31, 2.4260076602721181, 0.75, -0.25},
                  {2, -0.07, 1.2, -2.6529004630313806, 0.0, 0.0},
                  {3, 1.5882941362827566, -0.8730975881640244, 1.6755160819145563, 0.0, 1.3}};
  scene.objects = {{7, 0.12345678901234, -2.5, 0.0}, {8, -3.0, 0.0, -kPi}};
  scene.interactions = {{1, 2}, {2, 1}, {3, 7}};
  scene.room = {{0.47, 2.99}, {-3.46, 1.7}, {-3.23, 1.0}, {-4.74, 0.51}, {0.5, -0.35}};
  return scene;
}

/// Angle (cosine) between human `a`'s heading and the direction from `a` to `b`.
double headingCosine(const Human& a, const Human& b) {
  const Point2 heading(std::cos(a.yaw), std::sin(a.yaw));
  const Point2 to_b = Point2(b.x, b.y) - Point2(a.x, a.y);
  return heading.dot(to_b.normalized());
}

/// A file in the temporary directory, removed when the guard goes out of scope.
class TempFile {
 public:
  TempFile() {
    std::random_device random;
    const auto now = std::chrono::steady_clock::now().time_since_epoch().count();
    path_ =
        std::filesystem::temp_directory_path() /
        ("sngnn2d_test_socnav1_" + std::to_string(now) + "_" + std::to_string(random()) + ".jsonl");
  }
  ~TempFile() {
    std::error_code ignored;
    std::filesystem::remove(path_, ignored);
  }
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;

  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

// ---- Conversion ---------------------------------------------------------------------------------

TEST(SocNav1, ConvertsScreenPositionToRobotFrame) {
  // Screen: 1 m to the right, 2 m up. Robot frame: 2 m ahead, 1 m to the right (y = -1).
  const Scene scene =
      parseSocNav1(R"({"humans": [{"id": 1, "xPos": 100, "yPos": -200, "orientation": 90}]})");
  ASSERT_EQ(scene.humans.size(), 1u);
  EXPECT_EQ(scene.humans[0].id, 1);
  EXPECT_NEAR(scene.humans[0].x, 2.0, kTol);
  EXPECT_NEAR(scene.humans[0].y, -1.0, kTol);
}

TEST(SocNav1, OrientationNinetyFacesRobotRight) {
  // 90 degrees clockwise on screen from screen-up: facing screen-right, the robot's right.
  const Scene scene =
      parseSocNav1(R"({"humans": [{"id": 1, "xPos": 100, "yPos": -200, "orientation": 90}]})");
  ASSERT_EQ(scene.humans.size(), 1u);
  EXPECT_NEAR(scene.humans[0].yaw, -kPi / 2, kTol);
}

TEST(SocNav1, OrientationZeroFacesForward) {
  const Scene scene =
      parseSocNav1(R"({"humans": [{"id": 4, "xPos": -50, "yPos": 30, "orientation": 0}]})");
  ASSERT_EQ(scene.humans.size(), 1u);
  EXPECT_NEAR(scene.humans[0].yaw, 0.0, kTol);
  EXPECT_NEAR(scene.humans[0].x, -0.3, kTol);
  EXPECT_NEAR(scene.humans[0].y, 0.5, kTol);
}

TEST(SocNav1, ConvertsObjectsAndRoomLikeHumans) {
  const Scene scene =
      parseSocNav1(R"({"objects": [{"id": 9, "xPos": 100, "yPos": -200, "orientation": -45}],)"
                   R"( "room": [[100, -200], [-300, 0], [0, 400], [100, -200]]})");
  ASSERT_EQ(scene.objects.size(), 1u);
  EXPECT_EQ(scene.objects[0].id, 9);
  EXPECT_NEAR(scene.objects[0].x, 2.0, kTol);
  EXPECT_NEAR(scene.objects[0].y, -1.0, kTol);
  EXPECT_NEAR(scene.objects[0].yaw, kPi / 4, kTol);
  ASSERT_EQ(scene.room.size(), 3u);
  EXPECT_NEAR(scene.room[0].x(), 2.0, kTol);
  EXPECT_NEAR(scene.room[0].y(), -1.0, kTol);
  EXPECT_NEAR(scene.room[1].x(), 0.0, kTol);
  EXPECT_NEAR(scene.room[1].y(), 3.0, kTol);
  EXPECT_NEAR(scene.room[2].x(), -4.0, kTol);
  EXPECT_NEAR(scene.room[2].y(), 0.0, kTol);
}

TEST(SocNav1, PartnerLiesAlongHeadingInHandMadeScene) {
  // A faces screen-up (the robot's forward); B is 2 m further up the screen.
  const Scene scene =
      parseSocNav1(R"({"humans": [{"id": 1, "xPos": 0, "yPos": -100, "orientation": 0},)"
                   R"(            {"id": 2, "xPos": 0, "yPos": -300, "orientation": 180}],)"
                   R"( "links": [[1, 2, "interact"], [2, 1, "interact"]]})");
  ASSERT_EQ(scene.humans.size(), 2u);
  EXPECT_GT(headingCosine(scene.humans[0], scene.humans[1]), 0.99);
  EXPECT_GT(headingCosine(scene.humans[1], scene.humans[0]), 0.99);
}

TEST(SocNav1, KeepsIdentifierScoreAndLinksAsListed) {
  const Scene scene =
      parseSocNav1(R"({"identifier": "00042 C", "score": 37.5, "robot": {"id": 0},)"
                   R"( "humans": [{"id": 1, "xPos": 0, "yPos": 0, "orientation": 0},)"
                   R"(            {"id": 2, "xPos": 0, "yPos": 0, "orientation": 0}],)"
                   R"( "objects": [{"id": 3, "xPos": 0, "yPos": 0, "orientation": 0}],)"
                   R"( "links": [[1, 2, "interact"], [2, 1, "interact"], [2, 3, "interact"]]})");
  EXPECT_EQ(scene.identifier, "00042 C");
  ASSERT_TRUE(scene.score.has_value());
  EXPECT_EQ(*scene.score, 37.5);
  ASSERT_EQ(scene.interactions.size(), 3u);
  EXPECT_EQ(scene.interactions[0].a, 1);
  EXPECT_EQ(scene.interactions[0].b, 2);
  EXPECT_EQ(scene.interactions[1].a, 2);
  EXPECT_EQ(scene.interactions[1].b, 1);
  EXPECT_EQ(scene.interactions[2].a, 2);
  EXPECT_EQ(scene.interactions[2].b, 3);
}

TEST(SocNav1, MissingFieldsGiveEmptyScene) {
  const Scene scene = parseSocNav1("{}");
  EXPECT_TRUE(scene.identifier.empty());
  EXPECT_FALSE(scene.score.has_value());
  EXPECT_TRUE(scene.humans.empty());
  EXPECT_TRUE(scene.objects.empty());
  EXPECT_TRUE(scene.interactions.empty());
  EXPECT_TRUE(scene.room.empty());
}

TEST(SocNav1, AcceptsIntegerAndFloatNumbers) {
  const Scene ints = parseSocNav1(
      R"({"score": 50, "humans": [{"id": 3, "xPos": 100, "yPos": -20, "orientation": 45}]})");
  const Scene floats = parseSocNav1(
      R"({"score": 50.0, "humans": [{"id": 3.0, "xPos": 100.0, "yPos": -20.0, "orientation": 45.0}]})");
  expectScenesNear(floats, ints, 0.0);
  EXPECT_EQ(floats.humans.at(0).id, 3);
}

TEST(SocNav1, AcceptsNegativeAndExtremeInt32Ids) {
  const Scene scene =
      parseSocNav1(R"({"humans": [{"id": -2147483648, "xPos": 0, "yPos": 0, "orientation": 0},)"
                   R"(            {"id": 2147483647, "xPos": 0, "yPos": 0, "orientation": 0}]})");
  ASSERT_EQ(scene.humans.size(), 2u);
  EXPECT_EQ(scene.humans[0].id, std::numeric_limits<EntityId>::min());
  EXPECT_EQ(scene.humans[1].id, std::numeric_limits<EntityId>::max());
}

TEST(SocNav1, DropsClosingRoomPointOnlyWhenItRepeatsTheFirst) {
  const Scene closed = parseSocNav1(R"({"room": [[0, 0], [100, 0], [0, 100], [0, 0]]})");
  EXPECT_EQ(closed.room.size(), 3u);
  const Scene open = parseSocNav1(R"({"room": [[0, 0], [100, 0], [0, 100], [1, 1]]})");
  EXPECT_EQ(open.room.size(), 4u);
}

TEST(SocNav1, WritesRoomClosed) {
  Scene scene;
  scene.room = {{1.0, 0.0}, {0.0, 1.0}, {0.0, 0.0}};
  const std::string line = toSocNav1(scene);
  EXPECT_NE(line.find(R"("room":[[0.0,-100.0],[-100.0,0.0],[0.0,0.0],[0.0,-100.0]])"),
            std::string::npos)
      << line;
  EXPECT_EQ(line.find('\n'), std::string::npos);
}

TEST(SocNav1, RoundTripPreservesScene) {
  const Scene scene = richScene();
  expectScenesNear(parseSocNav1(toSocNav1(scene)), scene);
}

TEST(SocNav1, RoundTripWithoutScoreOrRoom) {
  Scene scene = richScene();
  scene.score.reset();
  scene.room.clear();
  scene.identifier = "quote \" backslash \\ newline \n";
  const std::string line = toSocNav1(scene);
  EXPECT_EQ(line.find('\n'), std::string::npos);
  expectScenesNear(parseSocNav1(line), scene);
}

TEST(SocNav1, MirrorTwiceIsIdentity) {
  const Scene scene = richScene();
  expectScenesNear(mirrorLeftRight(mirrorLeftRight(scene)), scene, 0.0);
}

TEST(SocNav1, MirrorNegatesYAndYawKeepingTheRest) {
  const Scene scene = richScene();
  const Scene mirrored = mirrorLeftRight(scene);
  Scene expected = scene;
  for (Human& h : expected.humans) {
    h.y = -h.y;
    h.yaw = -h.yaw;
    h.vy = -h.vy;  // a walker to the left walks to the right in the mirror; vx is kept
  }
  for (Object& o : expected.objects) {
    o.y = -o.y;
    o.yaw = -o.yaw;
  }
  for (Point2& p : expected.room) p.y() = -p.y();
  expectScenesNear(mirrored, expected, 0.0);
}

TEST(SocNav1, MirrorMatchesSocNav1Augmentation) {
  // SocNav1's augmentation: xPos -> -xPos, orientation -> -orientation, room x -> -x.
  const Scene original = parseSocNav1(
      R"({"identifier": "7 A", "score": 12,)"
      R"( "humans": [{"id": 1, "xPos": 120, "yPos": -35, "orientation": 30}],)"
      R"( "objects": [{"id": 2, "xPos": -40, "yPos": 80, "orientation": -100}],)"
      R"( "links": [[1, 2, "interact"]], "room": [[-300, -200], [250, -200], [250, 300], [-300, -200]]})");
  const Scene augmented = parseSocNav1(
      R"({"identifier": "7 A", "score": 12,)"
      R"( "humans": [{"id": 1, "xPos": -120, "yPos": -35, "orientation": -30}],)"
      R"( "objects": [{"id": 2, "xPos": 40, "yPos": 80, "orientation": 100}],)"
      R"( "links": [[1, 2, "interact"]], "room": [[300, -200], [-250, -200], [-250, 300], [300, -200]]})");
  expectScenesNear(mirrorLeftRight(original), augmented);
}

TEST(SocNav1, MirrorOfVelocitiesMatchesTheAugmentationInSocNav1Axes) {
  // xPos -> -xPos mirrors the screen x axis, so "vx" -> -"vx" and "vy" stays.
  const Scene original = parseSocNav1(
      R"({"humans": [{"id": 1, "xPos": 120, "yPos": -35, "orientation": 30, "vx": 40, "vy": -90}]})");
  const Scene augmented = parseSocNav1(
      R"({"humans": [{"id": 1, "xPos": -120, "yPos": -35, "orientation": -30, "vx": -40, "vy": -90}]})");
  expectScenesNear(mirrorLeftRight(original), augmented);
  ASSERT_EQ(original.humans.size(), 1u);
  EXPECT_NEAR(original.humans[0].vx, 0.9, kTol);
  EXPECT_NEAR(original.humans[0].vy, -0.4, kTol);
}

// ---- Velocities ---------------------------------------------------------------------------------

TEST(SocNav1, VelocityTowardsTheRobotsLeftHasPositiveVy) {
  // docs/conventions.md: screen-left (vx < 0) is the robot's left, vy > 0 in the robot frame;
  // screen-up (vy < 0) is ahead, vx > 0.
  const Scene left = parseSocNav1(
      R"({"humans": [{"id": 1, "xPos": 0, "yPos": -200, "orientation": 0, "vx": -120, "vy": 0}]})");
  ASSERT_EQ(left.humans.size(), 1u);
  EXPECT_NEAR(left.humans[0].vx, 0.0, kTol);
  EXPECT_NEAR(left.humans[0].vy, 1.2, kTol);
  const Scene ahead = parseSocNav1(
      R"({"humans": [{"id": 1, "xPos": 0, "yPos": -200, "orientation": 0, "vx": 0, "vy": -50}]})");
  ASSERT_EQ(ahead.humans.size(), 1u);
  EXPECT_NEAR(ahead.humans[0].vx, 0.5, kTol);
  EXPECT_NEAR(ahead.humans[0].vy, 0.0, kTol);
}

TEST(SocNav1, VelocityConvertsLikeThePositionDifferenceOverOneSecond) {
  // A walker's position one second later, converted, minus its position now: the velocity.
  const Scene now = parseSocNav1(
      R"({"humans": [{"id": 1, "xPos": 70, "yPos": -210, "orientation": 0, "vx": 33, "vy": -81}]})");
  const Scene later =
      parseSocNav1(R"({"humans": [{"id": 1, "xPos": 103, "yPos": -291, "orientation": 0}]})");
  ASSERT_EQ(now.humans.size(), 1u);
  ASSERT_EQ(later.humans.size(), 1u);
  EXPECT_NEAR(now.humans[0].vx, later.humans[0].x - now.humans[0].x, kTol);
  EXPECT_NEAR(now.humans[0].vy, later.humans[0].y - now.humans[0].y, kTol);
}

TEST(SocNav1, MissingVelocityIsZeroAndOneComponentAlone) {
  const Scene none =
      parseSocNav1(R"({"humans": [{"id": 1, "xPos": 0, "yPos": 0, "orientation": 0}]})");
  ASSERT_EQ(none.humans.size(), 1u);
  EXPECT_EQ(none.humans[0].vx, 0.0);
  EXPECT_EQ(none.humans[0].vy, 0.0);
  const Scene only_vy =
      parseSocNav1(R"({"humans": [{"id": 1, "xPos": 0, "yPos": 0, "orientation": 0, "vy": 20}]})");
  ASSERT_EQ(only_vy.humans.size(), 1u);
  EXPECT_NEAR(only_vy.humans[0].vx, -0.2, kTol);
  EXPECT_EQ(only_vy.humans[0].vy, 0.0);
}

TEST(SocNav1, WritesVelocityOnlyWhenNotZero) {
  Scene scene;
  scene.humans = {{1, 2.0, -1.0, 0.0, 0.0, 0.0}, {2, 1.0, 0.5, 0.0, 0.5, 0.25}};
  const std::string line = toSocNav1(scene);
  // The standing human is written exactly as before velocities existed.
  EXPECT_NE(line.find(R"({"id":1,"xPos":100.0,"yPos":-200.0,"orientation":0.0})"),
            std::string::npos)
      << line;
  EXPECT_NE(line.find(R"({"id":2,"xPos":-50.0,"yPos":-100.0,"orientation":0.0,"vx":-25.0,)"
                      R"("vy":-50.0})"),
            std::string::npos)
      << line;
  expectScenesNear(parseSocNav1(line), scene);
}

TEST(SocNav1, RejectsAVelocityThatIsNotANumber) {
  expectContains(
      parseErrorOf(
          R"({"humans": [{"id": 1, "xPos": 0, "yPos": 0, "orientation": 0, "vx": "fast"}]})"),
      {"humans[0].vx", "string", "expected a number"});
  expectContains(
      parseErrorOf(
          R"({"humans": [{"id": 1, "xPos": 0, "yPos": 0, "orientation": 0, "vy": null}]})"),
      {"humans[0].vy", "expected a number"});
}

// ---- Parse errors -------------------------------------------------------------------------------

TEST(SocNav1, RejectsNonJson) {
  expectContains(parseErrorOf("this is not json"), {"parseSocNav1", "not valid JSON"});
  expectContains(parseErrorOf(""), {"parseSocNav1", "not valid JSON"});
}

TEST(SocNav1, RejectsTruncatedJson) {
  expectContains(parseErrorOf(R"({"humans": [{"id": 1, "xPos")"), {"not valid JSON"});
}

TEST(SocNav1, RejectsTopLevelThatIsNotAnObject) {
  expectContains(parseErrorOf("[1, 2]"), {"array", "expected a JSON object"});
}

TEST(SocNav1, RejectsHumansNotAnArray) {
  expectContains(parseErrorOf(R"({"humans": {"id": 1}})"),
                 {"humans", "object", "expected an array"});
  expectContains(parseErrorOf(R"({"room": 3})"), {"room", "number", "expected an array"});
}

TEST(SocNav1, RejectsHumanWithoutXPos) {
  const std::string message =
      parseErrorOf(R"({"humans": [{"id": 1, "yPos": 0, "orientation": 0}]})");
  EXPECT_NE(message.find("xPos"), std::string::npos) << message;
  expectContains(message, {"humans[0].xPos is missing"});
}

TEST(SocNav1, RejectsXPosString) {
  const std::string message =
      parseErrorOf(R"({"humans": [{"id": 1, "xPos": 0, "yPos": 0, "orientation": 0},)"
                   R"( {"id": 2, "xPos": "12", "yPos": 0, "orientation": 0}]})");
  EXPECT_NE(message.find("humans[1].xPos"), std::string::npos) << message;
  expectContains(message, {"string", "\"12\"", "expected a number"});
}

TEST(SocNav1, RejectsWrongTypesOfOtherFields) {
  expectContains(parseErrorOf(R"({"identifier": 5})"), {"identifier", "number", "string"});
  expectContains(parseErrorOf(R"({"score": "high"})"), {"score", "string", "number"});
  expectContains(parseErrorOf(R"({"score": null})"), {"score", "null"});
  expectContains(parseErrorOf(R"({"robot": []})"), {"robot", "array"});
  expectContains(parseErrorOf(R"({"objects": [[1, 2]]})"), {"objects[0]", "array"});
  expectContains(
      parseErrorOf(R"({"objects": [{"id": 1, "xPos": 0, "yPos": true, "orientation": 0}]})"),
      {"objects[0].yPos", "boolean"});
  expectContains(parseErrorOf(R"({"links": [[1, "2", "interact"]]})"), {"links[0][1]", "string"});
  expectContains(parseErrorOf(R"({"room": [[0, 0], [1, null]]})"), {"room[1][1]", "null"});
}

TEST(SocNav1, RejectsFractionalId) {
  const std::string message =
      parseErrorOf(R"({"humans": [{"id": 1.5, "xPos": 0, "yPos": 0, "orientation": 0}]})");
  expectContains(message, {"humans[0].id", "1.5", "not an integer"});
}

TEST(SocNav1, RejectsIdOutsideInt32) {
  expectContains(
      parseErrorOf(
          R"({"humans": [{"id": 1099511627776, "xPos": 0, "yPos": 0, "orientation": 0}]})"),
      {"humans[0].id", "1099511627776", "int32"});
  expectContains(
      parseErrorOf(R"({"objects": [{"id": -2147483649, "xPos": 0, "yPos": 0, "orientation": 0}]})"),
      {"objects[0].id", "-2147483649", "int32"});
  expectContains(parseErrorOf(R"({"links": [[1, 2147483648, "interact"]]})"),
                 {"links[0][1]", "2147483648", "int32"});
}

TEST(SocNav1, RejectsLinkWithTwoElements) {
  expectContains(parseErrorOf(R"({"links": [[1, 2, "interact"], [1, 2]]})"),
                 {"links[1]", "2 elements", "expected 3"});
}

TEST(SocNav1, RejectsUnknownLinkKind) {
  EXPECT_EQ(parseErrorOf(R"({"links": [[1, 2, "interact"], [2, 1, "interact"], [1, 3, "foo"]]})"),
            R"(parseSocNav1: links[2][2] = "foo" is not "interact")");
  expectContains(parseErrorOf(R"({"links": [[1, 2, 7]]})"), {"links[0][2]", "number"});
}

TEST(SocNav1, RejectsRoomPointWithThreeCoordinates) {
  expectContains(parseErrorOf(R"({"room": [[0, 0], [1, 2, 3], [4, 5]]})"),
                 {"room[1]", "3 coordinates", "expected 2"});
}

TEST(SocNav1, RejectsLineTooLong) {
  std::string line = "{}";
  line.resize(kMaxSocNav1LineBytes + 1, ' ');
  expectContains(parseErrorOf(line), {"kMaxSocNav1LineBytes", std::to_string(line.size())});
}

TEST(SocNav1, AcceptsLineOfMaximumLength) {
  std::string line = R"({"identifier": "long"})";
  line.resize(kMaxSocNav1LineBytes, ' ');
  EXPECT_EQ(parseSocNav1(line).identifier, "long");
}

TEST(SocNav1, RejectsDeepNestingWithoutCrashing) {
  expectContains(parseErrorOf(std::string(100000, '[')), {"nests deeper"});
  expectContains(parseErrorOf(std::string(100000, '{')), {"nests deeper"});
  std::string balanced = R"({"humans": )" + std::string(50000, '[') + std::string(50000, ']') + "}";
  expectContains(parseErrorOf(balanced), {"nests deeper"});
}

TEST(SocNav1, BracketsInsideStringsDoNotCountAsNesting) {
  const std::string identifier = std::string(100, '[') + "\\\"" + std::string(100, '{');
  const Scene scene = parseSocNav1(R"({"identifier": ")" + identifier + R"("})");
  EXPECT_EQ(scene.identifier, std::string(100, '[') + "\"" + std::string(100, '{'));
}

TEST(SocNav1, ParseErrorIsTheOnlyException) {
  // Inputs that make nlohmann throw its own exceptions (invalid UTF-8, bad escapes, ...).
  for (const std::string& line :
       {std::string("{\"identifier\": \"\xff\xfe\"}"), std::string(R"({"identifier": "\uD800"})"),
        std::string("{\"a\": 1}\x01"), std::string(1, '\0'),
        std::string(R"({"humans": [{"id": 1e999}]})")}) {
    EXPECT_THROW(parseSocNav1(line), ParseError) << line;
  }
}

// ---- readSocNav1 --------------------------------------------------------------------------------

constexpr const char* kGoodLine = R"({"identifier": "good", "humans": [], "room": []})";

TEST(ReadSocNav1, ReturnsOneRecordPerNonEmptyLine) {
  std::istringstream in(std::string(kGoodLine) + "\n{\"humans\": 3}\n\n" + kGoodLine + "\n");
  const std::vector<SocNav1Record> records = readSocNav1(in);
  ASSERT_EQ(records.size(), 3u);
  EXPECT_EQ(records[0].line_number, 1u);
  EXPECT_EQ(records[1].line_number, 2u);
  EXPECT_EQ(records[2].line_number, 4u);
  ASSERT_TRUE(records[0].scene.has_value());
  EXPECT_EQ(records[0].scene->identifier, "good");
  EXPECT_TRUE(records[0].error.empty());
  EXPECT_FALSE(records[1].scene.has_value());
  expectContains(records[1].error, {"parseSocNav1", "humans"});
  ASSERT_TRUE(records[2].scene.has_value());
}

TEST(ReadSocNav1, SkipsWhitespaceOnlyLinesAndHandlesCarriageReturns) {
  std::istringstream in(std::string(kGoodLine) + "\r\n \t\r\n\r\n" + kGoodLine + "\r\n" +
                        kGoodLine);
  const std::vector<SocNav1Record> records = readSocNav1(in);
  ASSERT_EQ(records.size(), 3u);
  EXPECT_EQ(records[0].line_number, 1u);
  EXPECT_EQ(records[1].line_number, 4u);
  EXPECT_EQ(records[2].line_number, 5u);  // last line without a newline
  for (const SocNav1Record& record : records) {
    EXPECT_TRUE(record.scene.has_value()) << record.error;
  }
}

TEST(ReadSocNav1, CarriageReturnDoesNotCountTowardsLineLength) {
  std::string longest = kGoodLine;
  longest.resize(kMaxSocNav1LineBytes, ' ');
  std::istringstream in(longest + "\r\n");
  const std::vector<SocNav1Record> records = readSocNav1(in);
  ASSERT_EQ(records.size(), 1u);
  EXPECT_TRUE(records[0].scene.has_value()) << records[0].error;
}

TEST(ReadSocNav1, EmptyStreamGivesNoRecords) {
  std::istringstream in("");
  EXPECT_TRUE(readSocNav1(in).empty());
}

TEST(ReadSocNav1, ReportsOverlongLineAndGoesOn) {
  std::string overlong = "{}";
  overlong.resize(kMaxSocNav1LineBytes + 10, ' ');
  std::istringstream in(overlong + "\n" + kGoodLine + "\n");
  const std::vector<SocNav1Record> records = readSocNav1(in);
  ASSERT_EQ(records.size(), 2u);
  EXPECT_FALSE(records[0].scene.has_value());
  expectContains(records[0].error, {"line 1", "kMaxSocNav1LineBytes"});
  EXPECT_EQ(records[1].line_number, 2u);
  EXPECT_TRUE(records[1].scene.has_value());
}

// ---- Files --------------------------------------------------------------------------------------

TEST(SocNav1File, WriteThenReadRoundTrip) {
  const TempFile file;
  Scene second = richScene();
  second.identifier = "second";
  second.score.reset();
  const std::vector<Scene> scenes = {richScene(), Scene{}, mirrorLeftRight(second)};
  writeSocNav1File(file.path(), scenes);
  const std::vector<SocNav1Record> records = readSocNav1File(file.path());
  ASSERT_EQ(records.size(), scenes.size());
  for (std::size_t i = 0; i < scenes.size(); ++i) {
    SCOPED_TRACE("scene " + std::to_string(i));
    EXPECT_EQ(records[i].line_number, i + 1);
    ASSERT_TRUE(records[i].scene.has_value()) << records[i].error;
    expectScenesNear(*records[i].scene, scenes[i]);
  }
}

TEST(SocNav1File, ReadMissingFileThrows) {
  const TempFile file;  // never created
  EXPECT_THROW(readSocNav1File(file.path()), std::runtime_error);
  EXPECT_THROW(readSocNav1File(std::filesystem::temp_directory_path()), std::runtime_error);
}

TEST(SocNav1File, WriteIntoMissingDirectoryThrows) {
  const TempFile file;
  EXPECT_THROW(writeSocNav1File(file.path() / "no" / "such.jsonl", {Scene{}}), std::runtime_error);
}

// ---- The real data ------------------------------------------------------------------------------

/// `<socnav1Dir()>/<name>` when that file exists, else nullopt (the test then skips).
std::optional<std::filesystem::path> dataFile(const char* name) {
  std::filesystem::path file = socnav1Dir() / name;
  if (!std::filesystem::is_regular_file(file)) return std::nullopt;
  return file;
}

std::string missingDataMessage() {
  return "SocNav1 not found at " + socnav1Dir().string() +
         "; fetch it with scripts/fetch-socnav1.sh";
}

TEST(SocNav1Data, PartnersFaceEachOther) {
  const auto data_file = dataFile("train.jsonl");
  if (!data_file) GTEST_SKIP() << missingDataMessage();
  std::vector<double> cosines;
  for (const SocNav1Record& record : readSocNav1File(*data_file)) {
    ASSERT_TRUE(record.scene.has_value()) << "line " << record.line_number << ": " << record.error;
    std::map<EntityId, const Human*> humans;
    for (const Human& h : record.scene->humans) humans[h.id] = &h;
    for (const Interaction& link : record.scene->interactions) {
      const auto a = humans.find(link.a);
      const auto b = humans.find(link.b);
      if (a == humans.end() || b == humans.end()) continue;  // human-object link
      cosines.push_back(headingCosine(*a->second, *b->second));
    }
  }
  ASSERT_GT(cosines.size(), 1000u);
  const auto middle = cosines.begin() + static_cast<std::ptrdiff_t>(cosines.size() / 2);
  std::nth_element(cosines.begin(), middle, cosines.end());
  EXPECT_GT(*middle, 0.9) << "median cos(heading, direction to partner) over " << cosines.size()
                          << " human-human links";
}

/// Every line of `file` parses and validates with the default limits; returns the line count.
std::size_t expectAllLinesValid(const std::filesystem::path& file) {
  const std::vector<SocNav1Record> records = readSocNav1File(file);
  std::size_t failures = 0;
  for (const SocNav1Record& record : records) {
    std::string problem = record.error;
    if (record.scene) problem = checkScene(*record.scene).value_or("");
    if (!problem.empty() && ++failures <= 5) {
      ADD_FAILURE() << file.filename().string() << " line " << record.line_number << ": "
                    << problem;
    }
  }
  EXPECT_EQ(failures, 0u) << file.string();
  return records.size();
}

TEST(SocNav1Data, AllTrainLinesParseAndValidate) {
  const auto data_file = dataFile("train.jsonl");
  if (!data_file) GTEST_SKIP() << missingDataMessage();
  EXPECT_EQ(expectAllLinesValid(*data_file), 7972u);
}

TEST(SocNav1Data, AllDevLinesParseAndValidate) {
  const auto data_file = dataFile("dev.jsonl");
  if (!data_file) GTEST_SKIP() << missingDataMessage();
  EXPECT_EQ(expectAllLinesValid(*data_file), 556u);
}

}  // namespace
}  // namespace sngnn2d
