// Private helpers of the adapters: error messages that name the function, the field and the
// value, and the OpenCV views of our Eigen grids. Not installed.
#pragma once

#include <cmath>
#include <sstream>
#include <string>
#include <string_view>

#include "sngnn2d/adapters/errors.hpp"
#include "sngnn2d/adapters/grid.hpp"
#include "sngnn2d/base/check.hpp"

namespace sngnn2d::adapters::detail {

using check::message;
using check::num;

[[noreturn]] inline void throwConfig(std::string_view where, std::string_view field, double value,
                                     std::string_view requirement) {
  throw ConfigError(message(where, field, value, requirement));
}

[[noreturn]] inline void throwMap(std::string_view where, std::string_view field, double value,
                                  std::string_view requirement) {
  throw InvalidMapError(message(where, field, value, requirement));
}

/// Throws ConfigError unless v is finite and > 0.
inline void requirePositive(double v, std::string_view where, std::string_view field) {
  check::positive<ConfigError>(v, where, field);
}

/// Throws ConfigError unless v is finite.
inline void requireFiniteValue(double v, std::string_view where, std::string_view field) {
  check::finite<ConfigError>(v, where, field);
}

/// Throws ConfigError unless the pose is finite.
inline void requireFinitePose(const Pose2D& p, std::string_view where, std::string_view field) {
  const std::string f(field);
  requireFiniteValue(p.x, where, f + ".x");
  requireFiniteValue(p.y, where, f + ".y");
  requireFiniteValue(p.yaw, where, f + ".yaw");
}

/// "field(r, c)" for messages.
inline std::string cellField(std::string_view field, Eigen::Index r, Eigen::Index c) {
  std::string s(field);
  s += '(' + std::to_string(r) + ", " + std::to_string(c) + ')';
  return s;
}

}  // namespace sngnn2d::adapters::detail
