// fuzz_socnav1: the SocNav1 JSON-lines reader and scene validation on arbitrary bytes.
//
// The bytes go to parseSocNav1 as one line and to readSocNav1 as a JSON-lines stream; every scene
// that parses goes to checkScene and validateScene. Allowed: ParseError from parseSocNav1 (its
// documented error), a message from checkScene, InvalidSceneError from validateScene. A bug:
// any other exception (readSocNav1 and checkScene are documented never to throw), a sanitizer
// report, a leak, a hang, or one of these properties failing:
//  - checkScene and validateScene agree (same verdict, same message after the function name);
//  - readSocNav1 returns each non-blank line once, in order, with a scene or an error text;
//  - toSocNav1 never throws, and a valid scene survives parseSocNav1(toSocNav1(s)) up to float
//    rounding (socnav1.hpp promises it) and is still valid.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "fuzz_common.hpp"
#include "sngnn2d/errors.hpp"
#include "sngnn2d/scene.hpp"
#include "sngnn2d/socnav1.hpp"
#include "sngnn2d/validate.hpp"

namespace sngnn2d::fuzz {
namespace {

/// Relative tolerance of the round trip (two conversions, each a multiply and a divide).
constexpr double kRoundTripTol = 1e-12;

bool close(double a, double b) {
  return std::abs(a - b) <= kRoundTripTol * std::max({1.0, std::abs(a), std::abs(b)});
}

std::string num(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

/// validateScene's verdict as checkScene's: the message without "validateScene: ", or nullopt.
std::optional<std::string> validateVerdict(const Scene& scene, const SceneLimits& limits) {
  try {
    validateScene(scene, limits);
    return std::nullopt;
  } catch (const InvalidSceneError& e) {
    const std::string what = e.what();
    const std::string prefix = "validateScene: ";
    SNGNN2D_FUZZ_CHECK(what.rfind(prefix, 0) == 0, "message \"" + what + "\"");
    return what.substr(prefix.size());
  } catch (const std::exception& e) {
    failUnexpected(__FILE__, __LINE__, "validateScene", e);
  }
}

/// checkScene's verdict, checked against validateScene's.
std::optional<std::string> verdict(const Scene& scene, const SceneLimits& limits = {}) {
  const std::optional<std::string> checked = checkScene(scene, limits);
  const std::optional<std::string> validated = validateVerdict(scene, limits);
  SNGNN2D_FUZZ_CHECK(checked.has_value() == validated.has_value(),
                     "checkScene says \"" + checked.value_or("valid") + "\", validateScene \"" +
                         validated.value_or("valid") + "\"");
  if (checked) {
    const std::string prefix = "checkScene: ";
    SNGNN2D_FUZZ_CHECK(checked->rfind(prefix, 0) == 0, "message \"" + *checked + "\"");
    SNGNN2D_FUZZ_CHECK(checked->substr(prefix.size()) == *validated,
                       "\"" + *checked + "\" vs \"" + *validated + "\"");
  }
  return checked;
}

/// parseSocNav1(toSocNav1(scene)) equals `scene` up to float rounding, and is valid again.
void checkRoundTrip(const Scene& scene) {
  std::string line;
  try {
    line = toSocNav1(scene);
  } catch (const std::exception& e) {
    failUnexpected(__FILE__, __LINE__, "toSocNav1", e);
  }
  Scene back;
  try {
    back = parseSocNav1(line);
  } catch (const std::exception& e) {
    fail(__FILE__, __LINE__,
         "a valid scene does not read back: " + std::string(e.what()) + "\n  written: " + line);
  }
  const auto where = [&](const std::string& what) { return what + "\n  written: " + line; };
  SNGNN2D_FUZZ_CHECK(back.identifier == scene.identifier, where("identifier"));
  SNGNN2D_FUZZ_CHECK(back.score.has_value() == scene.score.has_value(), where("score presence"));
  if (scene.score) {
    SNGNN2D_FUZZ_CHECK(close(*back.score, *scene.score), where("score " + num(*back.score)));
  }
  SNGNN2D_FUZZ_CHECK(back.humans.size() == scene.humans.size(), where("human count"));
  for (std::size_t i = 0; i < scene.humans.size(); ++i) {
    const Human& a = scene.humans[i];
    const Human& b = back.humans[i];
    SNGNN2D_FUZZ_CHECK(
        a.id == b.id && close(a.x, b.x) && close(a.y, b.y) && close(a.yaw, b.yaw),
        where("humans[" + std::to_string(i) + "]: x " + num(a.x) + " -> " + num(b.x) + ", y " +
              num(a.y) + " -> " + num(b.y) + ", yaw " + num(a.yaw) + " -> " + num(b.yaw)));
    SNGNN2D_FUZZ_CHECK(close(a.vx, b.vx) && close(a.vy, b.vy),
                       where("humans[" + std::to_string(i) + "]: vx " + num(a.vx) + " -> " +
                             num(b.vx) + ", vy " + num(a.vy) + " -> " + num(b.vy)));
  }
  SNGNN2D_FUZZ_CHECK(back.objects.size() == scene.objects.size(), where("object count"));
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const Object& a = scene.objects[i];
    const Object& b = back.objects[i];
    SNGNN2D_FUZZ_CHECK(
        a.id == b.id && close(a.x, b.x) && close(a.y, b.y) && close(a.yaw, b.yaw),
        where("objects[" + std::to_string(i) + "]: yaw " + num(a.yaw) + " -> " + num(b.yaw)));
  }
  SNGNN2D_FUZZ_CHECK(back.interactions.size() == scene.interactions.size(), where("link count"));
  for (std::size_t i = 0; i < scene.interactions.size(); ++i) {
    SNGNN2D_FUZZ_CHECK(back.interactions[i].a == scene.interactions[i].a &&
                           back.interactions[i].b == scene.interactions[i].b,
                       where("links[" + std::to_string(i) + "]"));
  }
  // The room is written closed and the closing point dropped on reading. A last point within
  // the reader's tolerance (1e-9 m) of the first may cross that tolerance by rounding: then the
  // two rooms differ by that one point.
  const std::size_t n = std::min(back.room.size(), scene.room.size());
  SNGNN2D_FUZZ_CHECK(std::max(back.room.size(), scene.room.size()) - n <= 1, where("room size"));
  if (back.room.size() != scene.room.size()) {
    const auto& longer = back.room.size() > scene.room.size() ? back.room : scene.room;
    SNGNN2D_FUZZ_CHECK((longer.back() - longer.front()).cwiseAbs().maxCoeff() <= 1.0001e-9,
                       where("room size"));
  }
  for (std::size_t i = 0; i < n; ++i) {
    SNGNN2D_FUZZ_CHECK(
        close(back.room[i].x(), scene.room[i].x()) && close(back.room[i].y(), scene.room[i].y()),
        where("room[" + std::to_string(i) + "]"));
  }
  // Valid again, with the limits widened by the rounding the conversions may add.
  SceneLimits loose;
  loose.max_abs_coordinate_m *= 1.0 + 1e-9;
  loose.min_room_area_m2 *= 1.0 - 1e-6;
  if (auto problem = verdict(back, loose)) {
    if (back.room.size() == scene.room.size()) {
      fail(__FILE__, __LINE__, where("the scene read back is invalid: " + *problem));
    }
  }
}

void checkParsed(const Scene& scene) {
  const std::optional<std::string> problem = verdict(scene);
  note(problem.value_or("valid scene, round trip checked"));
  if (!problem) checkRoundTrip(scene);
}

}  // namespace
}  // namespace sngnn2d::fuzz

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace sngnn2d;
  using namespace sngnn2d::fuzz;
  const std::string_view text(reinterpret_cast<const char*>(data), size);

  // The bytes as one line (newlines inside are JSON whitespace).
  std::optional<Scene> scene;
  try {
    scene = parseSocNav1(text);
  } catch (const ParseError& e) {
    note(e.what());
    SNGNN2D_FUZZ_CHECK(std::string_view(e.what()).rfind("parseSocNav1: ", 0) == 0, e.what());
  } catch (const std::exception& e) {
    failUnexpected(__FILE__, __LINE__, "parseSocNav1", e);
  }
  if (scene) checkParsed(*scene);

  // The bytes as a JSON-lines stream.
  std::istringstream in{std::string(text)};
  std::vector<SocNav1Record> records;
  try {
    records = readSocNav1(in);
  } catch (const std::exception& e) {
    failUnexpected(__FILE__, __LINE__, "readSocNav1 (documented never to throw)", e);
  }
  const std::size_t lines =
      static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')) + 1;
  std::size_t previous = 0;
  for (const SocNav1Record& record : records) {
    SNGNN2D_FUZZ_CHECK(record.line_number > previous && record.line_number <= lines,
                       "line number " + std::to_string(record.line_number) + " after " +
                           std::to_string(previous) + " of " + std::to_string(lines));
    previous = record.line_number;
    SNGNN2D_FUZZ_CHECK(record.scene.has_value() != !record.error.empty(),
                       "a record needs a scene or an error, not both: " + record.error);
    if (record.scene) checkParsed(*record.scene);
  }
  return 0;
}

// ---- Seeds --------------------------------------------------------------------------------

namespace sngnn2d::fuzz {

int makeSeeds(const std::filesystem::path& dir) {
  // Written for this corpus (not taken from SocNav1): scenes shaped like its lines, then lines
  // that hit each error path of the reader and each rule of the validation.
  const std::string room =
      R"("room": [[-350, -400], [350, -400], [350, 300], [-350, 300], [-350, -400]])";
  const std::vector<std::pair<std::string, std::string>> seeds = {
      {"empty_room", R"({"identifier": "f empty", "humans": [], "objects": [], "links": [], )" +
                         room + R"(, "robot": {"id": 0}})"},
      {"one_person",
       R"({"identifier": "f one", "score": 62, "humans": [{"id": 1, "xPos": 120.5, "yPos": -80.25, "orientation": 30}], "objects": [], "links": [], )" +
           room + R"(, "robot": {"id": 0}})"},
      {"walkers",
       R"({"identifier": "f walkers", "humans": [{"id": 1, "xPos": 120, "yPos": -80, "orientation": 30, "vx": 50, "vy": -86.6}, {"id": 2, "xPos": -60, "yPos": 40, "orientation": 0, "vy": -120}, {"id": 3, "xPos": 0, "yPos": -200, "orientation": 0, "vx": 0, "vy": 0}], "objects": [], "links": [], )" +
           room + R"(, "robot": {"id": 0}})"},
      {"pair_talking",
       R"({"identifier": "f pair", "score": 41.5, "humans": [{"id": 3, "xPos": -40, "yPos": -150, "orientation": 90}, {"id": 4, "xPos": 40, "yPos": -150, "orientation": -90}], "objects": [], "links": [[3, 4, "interact"], [4, 3, "interact"]], )" +
           room + R"(, "robot": {"id": 0}})"},
      {"person_laptop",
       R"({"identifier": "f laptop", "humans": [{"id": 1, "xPos": -200, "yPos": 100, "orientation": 180}], "objects": [{"id": 2, "xPos": -200, "yPos": 160, "orientation": 0}], "links": [[1, 2, "interact"]], "room": [[-300, -300], [300, -300], [300, 300], [-300, 300], [-300, -300]], "robot": {"id": 0}})"},
      {"l_room_busy",
       R"({"identifier": "f busy", "score": 12, "humans": [{"id": 1, "xPos": 10, "yPos": -300, "orientation": 170}, {"id": 2, "xPos": 60, "yPos": -310, "orientation": -10}, {"id": 5, "xPos": 250, "yPos": 80, "orientation": -135}], "objects": [{"id": 7, "xPos": 260, "yPos": 150, "orientation": 45}, {"id": 8, "xPos": -250, "yPos": 250, "orientation": 0}], "links": [[1, 2, "interact"], [2, 1, "interact"], [5, 7, "interact"]], "room": [[-400, -450], [400, -450], [400, 50], [150, 50], [150, 350], [-400, 350], [-400, -450]], "robot": {"id": 0}})"},
      {"open_room_float_ids",
       R"({"identifier": "f open", "humans": [{"id": 2.0, "xPos": 0, "yPos": 0, "orientation": 0}], "objects": [{"id": -7, "xPos": 1e2, "yPos": -1e2, "orientation": 720}], "links": [[2.0, -7, "interact"]], "room": [[-100, -100], [100, -100], [100, 100]], "robot": {"id": 0}})"},
      {"no_room_no_links",
       R"({"identifier": "", "humans": [{"id": 2147483647, "xPos": -9999, "yPos": 9999, "orientation": -1e3}], "objects": [{"id": -2147483648, "xPos": 0.5, "yPos": 0.5, "orientation": 0.5}]})"},
      {"minimal_object", R"({})"},
      {"jsonl_three_lines",
       R"({"identifier": "a", "humans": [{"id": 1, "xPos": 0, "yPos": -100, "orientation": 0}]})"
       "\r\n\n   \n"
       R"({"identifier": "b", "humans": [], "room": [[0, 0], [100, 0], [0, 100], [0, 0]]})"
       "\nnot json\n"},
      // Parse errors.
      {"err_not_object", "[1, 2, 3]"},
      {"err_truncated", R"({"identifier": "t", "humans": [{"id": 1, "xPos": )"},
      {"err_missing_ypos", R"({"humans": [{"id": 1, "xPos": 0, "orientation": 0}]})"},
      {"err_string_number", R"({"humans": [{"id": 1, "xPos": "0", "yPos": 0, "orientation": 0}]})"},
      {"err_velocity_type",
       R"({"humans": [{"id": 1, "xPos": 0, "yPos": 0, "orientation": 0, "vx": "fast"}]})"},
      {"err_id_fraction", R"({"humans": [{"id": 1.5, "xPos": 0, "yPos": 0, "orientation": 0}]})"},
      {"err_id_range",
       R"({"objects": [{"id": 2147483648, "xPos": 0, "yPos": 0, "orientation": 0}]})"},
      {"err_link_kind",
       R"({"humans": [{"id": 1, "xPos": 0, "yPos": 0, "orientation": 0}], "links": [[1, 1, "look"], [1]]})"},
      {"err_room_point", R"({"room": [[0, 0, 0], [1, 1]]})"},
      {"err_robot_type", R"({"robot": 0, "identifier": 5})"},
      {"err_deep_nesting", R"({"room": [[[[[[[[[[[[[[[[[[[0]]]]]]]]]]]]]]]]]]]})"},
      {"err_bad_utf8", "{\"identifier\": \"\xff\xfe\"}"},
      {"err_escape", R"({"identifier": "\ud800 \u0000 \" [ {", "humans": null})"},
      // Validation errors (the lines parse).
      {"inv_huge_coordinate",
       R"({"humans": [{"id": 1, "xPos": 1e300, "yPos": -1e-300, "orientation": 0}]})"},
      {"inv_fast_walker",
       R"({"humans": [{"id": 1, "xPos": 0, "yPos": -100, "orientation": 0, "vx": 1500, "vy": -2000}]})"},
      {"inv_overflow_number",
       R"({"humans": [{"id": 1, "xPos": 1e999, "yPos": 0, "orientation": 5e307}]})"},
      {"inv_duplicate_id",
       R"({"humans": [{"id": 1, "xPos": 0, "yPos": 0, "orientation": 0}], "objects": [{"id": 1, "xPos": 10, "yPos": 10, "orientation": 0}]})"},
      {"inv_dangling_link",
       R"({"humans": [{"id": 1, "xPos": 0, "yPos": 0, "orientation": 0}], "links": [[1, 9, "interact"]]})"},
      {"inv_two_objects",
       R"({"objects": [{"id": 1, "xPos": 0, "yPos": 0, "orientation": 0}, {"id": 2, "xPos": 9, "yPos": 0, "orientation": 0}], "links": [[1, 2, "interact"]]})"},
      {"inv_two_point_room", R"({"room": [[0, 0], [100, 100], [0, 0]]})"},
      {"inv_collinear_room", R"({"room": [[0, 0], [100, 0], [200, 0], [0, 0]]})"},
      {"inv_tiny_room", R"({"room": [[0, 0], [1, 0], [0, 1]]})"},
      {"inv_bow_tie_room", R"({"room": [[-100, -100], [100, 100], [100, -100], [-100, 100]]})"},
      {"inv_score", R"({"score": 100.000001, "humans": []})"},
      {"inv_limit_edge",
       R"({"humans": [{"id": 1, "xPos": 10000, "yPos": -10000, "orientation": 0}, {"id": 2, "xPos": -10000.000001, "yPos": 0, "orientation": 0}]})"},
      {"empty", ""},
  };
  for (const auto& [name, text] : seeds) writeSeed(dir, name + ".jsonl", text);

  // 65 humans in one line: one more than max_humans.
  std::string crowd = R"({"identifier": "f crowd", "humans": [)";
  for (int k = 0; k < 65; ++k) {
    crowd += (k ? ", " : "") + std::string(R"({"id": )") + std::to_string(k) + R"(, "xPos": )" +
             std::to_string(k * 7 - 200) + R"(, "yPos": -50, "orientation": 0})";
  }
  crowd += "]}";
  writeSeed(dir, "inv_crowd.jsonl", crowd);
  return static_cast<int>(seeds.size()) + 1;
}

}  // namespace sngnn2d::fuzz
