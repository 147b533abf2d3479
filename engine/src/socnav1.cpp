// SocNav1 JSON lines <-> engine scenes (declared in sngnn2d/socnav1.hpp). The frame conversion is
// the table of docs/conventions.md and lives only here:
//   x = -yPos / 100,   y = -xPos / 100,   yaw = -orientation * pi / 180   (and back on writing),
//   human velocities vx = -"vy" / 100,  vy = -"vx" / 100  ("vx", "vy" in cm/s along screen x, y).
//
// Robustness of the reader: a line longer than kMaxSocNav1LineBytes is rejected before parsing;
// nesting deeper than kMaxJsonDepth is rejected by a pre-scan before nlohmann::json sees the text;
// every nlohmann exception becomes a ParseError naming the field path and what was found.
#include "sngnn2d/socnav1.hpp"

#include <cmath>
#include <cstdint>
#include <fstream>
#include <istream>
#include <limits>
#include <nlohmann/json.hpp>
#include <numbers>
#include <stdexcept>
#include <string>
#include <system_error>
#include <type_traits>
#include <utility>
#include <vector>

#include "sngnn2d/errors.hpp"

namespace sngnn2d {
namespace {

using Json = nlohmann::json;
using OrderedJson = nlohmann::ordered_json;

/// Deepest nesting of arrays and objects accepted in a line. SocNav1 needs 3 (line, humans,
/// human); the limit only exists so that hostile input cannot exhaust memory or the stack.
constexpr int kMaxJsonDepth = 16;
/// The closing room point is dropped when it equals the first one within this [m].
constexpr double kClosingPointTolerance = 1e-9;
/// Longest rendering of a JSON value quoted in an error message [characters].
constexpr std::size_t kMaxQuotedChars = 48;
constexpr double kCmPerM = 100.0;

// The conversion, both ways. "+ 0.0" turns -0.0 into 0.0 so that zeros are written as "0.0".
double robotX(double y_pos_cm) {
  return -y_pos_cm / kCmPerM + 0.0;
}
double robotY(double x_pos_cm) {
  return -x_pos_cm / kCmPerM + 0.0;
}
double robotYaw(double orientation_deg) {
  return -orientation_deg * std::numbers::pi / 180.0 + 0.0;
}
double screenXPos(double y_m) {
  return -y_m * kCmPerM + 0.0;
}
double screenYPos(double x_m) {
  return -x_m * kCmPerM + 0.0;
}
double screenOrientation(double yaw_rad) {
  return -yaw_rad * 180.0 / std::numbers::pi + 0.0;
}
// Velocities are the linear part of the position conversion: vx = -vy_screen / 100 [m/s] from
// cm/s along screen y, vy = -vx_screen / 100 from cm/s along screen x (docs/conventions.md).
double robotVx(double vy_screen_cm_s) {
  return robotX(vy_screen_cm_s);
}
double robotVy(double vx_screen_cm_s) {
  return robotY(vx_screen_cm_s);
}
double screenVx(double vy_m_s) {
  return screenXPos(vy_m_s);
}
double screenVy(double vx_m_s) {
  return screenYPos(vx_m_s);
}

[[noreturn]] void fail(const std::string& what) {
  throw ParseError("parseSocNav1: " + what);
}

/// A JSON value as text for an error message, cut at kMaxQuotedChars.
std::string quote(const Json& value) {
  std::string text = value.dump(-1, ' ', false, Json::error_handler_t::replace);
  if (text.size() > kMaxQuotedChars) {
    text.resize(kMaxQuotedChars);
    text += "...";
  }
  return text;
}

/// "string \"abc\"", "array [1,2]": what was found, for "<path> is <found>, expected <what>".
std::string found(const Json& value) {
  return std::string(value.type_name()) + " " + quote(value);
}

[[noreturn]] void failType(const std::string& path, const Json& value, const char* expected) {
  fail(path + " is " + found(value) + ", expected " + expected);
}

std::string indexed(const std::string& path, std::size_t index) {
  return path + "[" + std::to_string(index) + "]";
}

/// Rejects nesting deeper than kMaxJsonDepth. Brackets inside strings do not count; the scan
/// does not judge the syntax otherwise (the parser does).
void checkNesting(std::string_view text) {
  int depth = 0;
  bool in_string = false;
  bool escaped = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (escaped) {
        escaped = false;
      } else if (c == '\\') {
        escaped = true;
      } else if (c == '"') {
        in_string = false;
      }
      continue;
    }
    if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > kMaxJsonDepth) {
        fail("JSON nests deeper than " + std::to_string(kMaxJsonDepth) + " levels (byte " +
             std::to_string(i) + ")");
      }
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
}

/// The member `key` of `object`, or nullptr when it is absent.
const Json* findMember(const Json& object, const char* key) {
  const auto it = object.find(key);
  return it == object.end() ? nullptr : &*it;
}

/// The member `key` of the object at `path`. @throws ParseError when it is absent.
const Json& requireMember(const Json& object, const char* key, const std::string& path) {
  const Json* value = findMember(object, key);
  if (value == nullptr) fail(path + "." + key + " is missing");
  return *value;
}

double toNumber(const Json& value, const std::string& path) {
  if (!value.is_number()) failType(path, value, "a number");
  return value.get<double>();
}

/// An id: a JSON integer (or a float with an integral value, e.g. 3.0) within int32.
EntityId toId(const Json& value, const std::string& path) {
  constexpr auto kMin = std::numeric_limits<EntityId>::min();
  constexpr auto kMax = std::numeric_limits<EntityId>::max();
  const auto outOfRange = [&] {
    fail(path + " = " + quote(value) + " is outside the int32 range of ids");
  };
  if (value.is_number_unsigned()) {
    const auto id = value.get<std::uint64_t>();
    if (id > static_cast<std::uint64_t>(kMax)) outOfRange();
    return static_cast<EntityId>(id);
  }
  if (value.is_number_integer()) {
    const auto id = value.get<std::int64_t>();
    if (id < kMin || id > kMax) outOfRange();
    return static_cast<EntityId>(id);
  }
  if (value.is_number_float()) {
    const double id = value.get<double>();
    if (!(std::trunc(id) == id)) fail(path + " = " + quote(value) + " is not an integer");
    if (id < kMin || id > kMax) outOfRange();
    return static_cast<EntityId>(id);
  }
  failType(path, value, "an integer id");
}

/// The array member `key` of the line, or nullptr when absent. @throws ParseError if not an array.
const Json* optionalArray(const Json& root, const char* key) {
  const Json* value = findMember(root, key);
  if (value != nullptr && !value->is_array()) failType(key, *value, "an array");
  return value;
}

/// A human or an object: {id, xPos, yPos, orientation}, converted to the robot frame. A human may
/// also carry its velocity, {vx, vy} in cm/s along screen x and y (both optional, 0 when absent).
template <typename Entity>
Entity parseEntity(const Json& item, const std::string& path) {
  if (!item.is_object()) failType(path, item, "an object {id, xPos, yPos, orientation}");
  Entity entity;
  entity.id = toId(requireMember(item, "id", path), path + ".id");
  const double x_pos = toNumber(requireMember(item, "xPos", path), path + ".xPos");
  const double y_pos = toNumber(requireMember(item, "yPos", path), path + ".yPos");
  const double orientation =
      toNumber(requireMember(item, "orientation", path), path + ".orientation");
  entity.x = robotX(y_pos);
  entity.y = robotY(x_pos);
  entity.yaw = robotYaw(orientation);
  if constexpr (std::is_same_v<Entity, Human>) {
    const Json* vx = findMember(item, "vx");
    const Json* vy = findMember(item, "vy");
    const double vx_screen = vx != nullptr ? toNumber(*vx, path + ".vx") : 0.0;
    const double vy_screen = vy != nullptr ? toNumber(*vy, path + ".vy") : 0.0;
    entity.vx = robotVx(vy_screen);
    entity.vy = robotVy(vx_screen);
  }
  return entity;
}

template <typename Entity>
std::vector<Entity> parseEntities(const Json& root, const char* key) {
  std::vector<Entity> entities;
  if (const Json* array = optionalArray(root, key)) {
    entities.reserve(array->size());
    for (std::size_t i = 0; i < array->size(); ++i) {
      entities.push_back(parseEntity<Entity>((*array)[i], indexed(key, i)));
    }
  }
  return entities;
}

std::vector<Interaction> parseLinks(const Json& root) {
  std::vector<Interaction> links;
  const Json* array = optionalArray(root, "links");
  if (array == nullptr) return links;
  links.reserve(array->size());
  for (std::size_t i = 0; i < array->size(); ++i) {
    const Json& item = (*array)[i];
    const std::string path = indexed("links", i);
    if (!item.is_array()) failType(path, item, "an array [a, b, \"interact\"]");
    if (item.size() != 3) {
      fail(path + " has " + std::to_string(item.size()) +
           " elements, expected 3: [a, b, \"interact\"]");
    }
    Interaction link;
    link.a = toId(item[0], indexed(path, 0));
    link.b = toId(item[1], indexed(path, 1));
    const Json& kind = item[2];
    if (!kind.is_string()) failType(indexed(path, 2), kind, "the string \"interact\"");
    if (kind.get_ref<const std::string&>() != "interact") {
      fail(indexed(path, 2) + " = " + quote(kind) + " is not \"interact\"");
    }
    links.push_back(link);
  }
  return links;
}

std::vector<Point2> parseRoom(const Json& root) {
  std::vector<Point2> room;
  const Json* array = optionalArray(root, "room");
  if (array == nullptr) return room;
  room.reserve(array->size());
  for (std::size_t i = 0; i < array->size(); ++i) {
    const Json& item = (*array)[i];
    const std::string path = indexed("room", i);
    if (!item.is_array()) failType(path, item, "an array [x, y]");
    if (item.size() != 2) {
      fail(path + " has " + std::to_string(item.size()) + " coordinates, expected 2: [x, y]");
    }
    const double x_pos = toNumber(item[0], indexed(path, 0));
    const double y_pos = toNumber(item[1], indexed(path, 1));
    room.emplace_back(robotX(y_pos), robotY(x_pos));
  }
  if (room.size() >= 2 &&
      (room.back() - room.front()).cwiseAbs().maxCoeff() <= kClosingPointTolerance) {
    room.pop_back();
  }
  return room;
}

Scene parseLine(std::string_view json_line) {
  if (json_line.size() > kMaxSocNav1LineBytes) {
    fail("line has " + std::to_string(json_line.size()) +
         " bytes, more than kMaxSocNav1LineBytes = " + std::to_string(kMaxSocNav1LineBytes));
  }
  checkNesting(json_line);
  Json root;
  try {
    root = Json::parse(json_line.begin(), json_line.end());
  } catch (const Json::exception& e) {
    fail(std::string("not valid JSON: ") + e.what());
  }
  if (!root.is_object()) failType("the line", root, "a JSON object");

  Scene scene;
  if (const Json* identifier = findMember(root, "identifier")) {
    if (!identifier->is_string()) failType("identifier", *identifier, "a string");
    scene.identifier = identifier->get<std::string>();
  }
  if (const Json* score = findMember(root, "score")) scene.score = toNumber(*score, "score");
  if (const Json* robot = findMember(root, "robot"); robot != nullptr && !robot->is_object()) {
    failType("robot", *robot, "an object {\"id\": 0}");
  }
  scene.humans = parseEntities<Human>(root, "humans");
  scene.objects = parseEntities<Object>(root, "objects");
  scene.interactions = parseLinks(root);
  scene.room = parseRoom(root);
  return scene;
}

bool isBlank(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v';
}

}  // namespace

Scene parseSocNav1(std::string_view json_line) {
  try {
    return parseLine(json_line);
  } catch (const ParseError&) {
    throw;
  } catch (const std::exception& e) {  // nlohmann::json::exception, std::bad_alloc, ...
    throw ParseError(std::string("parseSocNav1: ") + e.what());
  } catch (...) {
    throw ParseError("parseSocNav1: unknown error");
  }
}

std::string toSocNav1(const Scene& scene) {
  OrderedJson humans = OrderedJson::array();
  for (const Human& h : scene.humans) {
    OrderedJson human = {{"id", h.id},
                         {"xPos", screenXPos(h.y)},
                         {"yPos", screenYPos(h.x)},
                         {"orientation", screenOrientation(h.yaw)}};
    if (h.vx != 0.0 || h.vy != 0.0) {  // a standing human is written as before velocities existed
      human["vx"] = screenVx(h.vy);
      human["vy"] = screenVy(h.vx);
    }
    humans.push_back(std::move(human));
  }
  OrderedJson objects = OrderedJson::array();
  for (const Object& o : scene.objects) {
    objects.push_back({{"id", o.id},
                       {"xPos", screenXPos(o.y)},
                       {"yPos", screenYPos(o.x)},
                       {"orientation", screenOrientation(o.yaw)}});
  }
  OrderedJson links = OrderedJson::array();
  for (const Interaction& link : scene.interactions) {
    links.push_back(OrderedJson::array({link.a, link.b, "interact"}));
  }
  OrderedJson room = OrderedJson::array();
  for (const Point2& p : scene.room) {
    room.push_back(OrderedJson::array({screenXPos(p.y()), screenYPos(p.x())}));
  }
  if (!scene.room.empty()) room.push_back(room.front());  // SocNav1 rooms are written closed

  OrderedJson line = OrderedJson::object();
  line["identifier"] = scene.identifier;
  if (scene.score) line["score"] = *scene.score;
  line["robot"] = {{"id", 0}};
  line["humans"] = std::move(humans);
  line["objects"] = std::move(objects);
  line["links"] = std::move(links);
  line["room"] = std::move(room);
  // Invalid UTF-8 in the identifier is replaced (U+FFFD) rather than thrown; non-finite numbers
  // become null (JSON has no NaN), which parseSocNav1 rejects.
  return line.dump(-1, ' ', false, OrderedJson::error_handler_t::replace);
}

Scene mirrorLeftRight(const Scene& scene) {
  Scene mirrored = scene;
  for (Human& h : mirrored.humans) {
    h.y = -h.y;
    h.yaw = -h.yaw;
    h.vy = -h.vy;
  }
  for (Object& o : mirrored.objects) {
    o.y = -o.y;
    o.yaw = -o.yaw;
  }
  for (Point2& p : mirrored.room) p.y() = -p.y();
  return mirrored;
}

std::vector<SocNav1Record> readSocNav1(std::istream& in) {
  using Traits = std::streambuf::traits_type;
  std::vector<SocNav1Record> records;
  std::streambuf* buffer = in.rdbuf();
  if (buffer == nullptr) return records;

  std::string line;
  std::size_t line_number = 0;
  bool at_end = false;
  while (!at_end) {
    // Read one physical line, keeping at most kMaxSocNav1LineBytes + 1 bytes of it in memory.
    line.clear();
    bool read_any = false;
    bool blank = true;
    bool too_long = false;
    for (;;) {
      const Traits::int_type ch = buffer->sbumpc();
      if (Traits::eq_int_type(ch, Traits::eof())) {
        at_end = true;
        break;
      }
      read_any = true;
      const char c = Traits::to_char_type(ch);
      if (c == '\n') break;
      blank = blank && isBlank(c);
      if (line.size() <= kMaxSocNav1LineBytes) {
        line.push_back(c);
      } else {
        too_long = true;
      }
    }
    if (!read_any) break;  // the stream ended right after a newline
    ++line_number;
    if (blank) continue;
    if (!too_long && !line.empty() && line.back() == '\r') line.pop_back();
    too_long = too_long || line.size() > kMaxSocNav1LineBytes;

    SocNav1Record record;
    record.line_number = line_number;
    if (too_long) {
      record.error =
          "readSocNav1: line " + std::to_string(line_number) +
          " is longer than kMaxSocNav1LineBytes = " + std::to_string(kMaxSocNav1LineBytes) +
          " bytes";
    } else {
      try {
        record.scene = parseSocNav1(line);
      } catch (const ParseError& e) {
        record.error = e.what();
      }
    }
    records.push_back(std::move(record));
  }
  in.setstate(std::ios::eofbit);
  return records;
}

std::vector<SocNav1Record> readSocNav1File(const std::filesystem::path& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw std::runtime_error("readSocNav1File: \"" + path.string() + "\" is a directory");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("readSocNav1File: cannot open \"" + path.string() + "\"");
  return readSocNav1(in);
}

void writeSocNav1File(const std::filesystem::path& path, const std::vector<Scene>& scenes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) {
    throw std::runtime_error("writeSocNav1File: cannot open \"" + path.string() + "\" for writing");
  }
  for (const Scene& scene : scenes) {
    out << toSocNav1(scene) << '\n';
    if (!out) break;
  }
  out.close();
  if (!out) throw std::runtime_error("writeSocNav1File: writing \"" + path.string() + "\" failed");
}

}  // namespace sngnn2d
