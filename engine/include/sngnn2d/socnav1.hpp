// SocNav1 JSON lines: reading into and writing from engine scenes.
//
// SocNav1 is drawn in Qt screen coordinates: x right, y down, centimetres; the robot at the origin
// facing screen-up; `orientation` in degrees, 0 facing screen-up, growing clockwise on screen.
// The conversion to the robot frame of REP 103 (x forward, y left, metres, yaw counter-clockwise):
//   x = -yPos / 100,   y = -xPos / 100,   yaw = -orientation * pi / 180
// and the same for room points. A human's velocity, optional "vx" and "vy" in cm/s along screen x
// and y, converts like a position without the origin: vx = -"vy" / 100, vy = -"vx" / 100 [m/s].
// The inverse is used on writing. docs/conventions.md has the drawing.
//
// One JSON object a line: identifier (string), score (0..100, optional), humans (arrays of {id,
// xPos, yPos, orientation[, vx, vy]}; a missing vx or vy is 0) and objects (arrays of {id, xPos,
// yPos, orientation}), links (arrays [a, b, "interact"]), room (array of [x, y], closed: last
// point equals the first), robot ({"id": 0}).
#pragma once

#include <filesystem>
#include <functional>
#include <iosfwd>
#include <string>
#include <string_view>
#include <vector>

#include "sngnn2d/scene.hpp"

namespace sngnn2d {

/// Longest JSON line the reader accepts [bytes]; longer lines are rejected before parsing.
inline constexpr std::size_t kMaxSocNav1LineBytes = 4u << 20;

/// Parses one SocNav1 JSON object into a scene in the robot frame. The closing room point (equal
/// to the first) is dropped. Links are kept as interactions as they appear (both directions when
/// SocNav1 lists both). Does not validate ranges: call validateScene for that.
/// @throws ParseError naming the field when the line is not valid JSON or a field is missing or
///         of the wrong type.
Scene parseSocNav1(std::string_view json_line);

/// Serialises a scene as one SocNav1 JSON object (no trailing newline); the room is written
/// closed (first point repeated at the end). A human's "vx" and "vy" are written only when its
/// velocity is not zero, so scenes of standing people are written exactly as before velocities
/// existed. parseSocNav1(toSocNav1(s)) == s up to float rounding.
std::string toSocNav1(const Scene& scene);

/// Mirrors a scene left-right as SocNav1's augmentation does (xPos -> -xPos, orientation ->
/// -orientation, room x -> -x, and a human's "vx" -> -"vx"), which in the robot frame is
/// y -> -y, yaw -> -yaw, vy -> -vy.
Scene mirrorLeftRight(const Scene& scene);

/// One line of a JSON-lines file: its 1-based number and either a scene or the error text.
struct SocNav1Record {
  std::size_t line_number = 0;
  std::optional<Scene> scene;  ///< empty when the line failed to parse
  std::string error;           ///< set when scene is empty
};

/// Reads every non-empty line of a JSON-lines stream. Bad lines are returned with their error,
/// never thrown, so a caller can report and skip them.
std::vector<SocNav1Record> readSocNav1(std::istream& in);

/// Reads a JSON-lines file. @throws std::runtime_error when the file cannot be opened.
std::vector<SocNav1Record> readSocNav1File(const std::filesystem::path& path);

/// Writes scenes as JSON lines, one per line. @throws std::runtime_error on I/O failure.
void writeSocNav1File(const std::filesystem::path& path, const std::vector<Scene>& scenes);

}  // namespace sngnn2d
