// Validation helpers: the one way a setting or input field is checked and reported. Each failure
// throws Error (default ConfigError) with the message "<where>: <field> = <value> <requirement>",
// e.g. "SimulatorConfig: dt_s = -0.1 must be finite and > 0".
#pragma once

#include <cmath>
#include <sstream>
#include <string>
#include <string_view>

#include "sngnn2d/errors.hpp"

namespace sngnn2d::check {

/// A number as messages print it: up to 10 significant digits, "nan", "inf", "-inf".
inline std::string num(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}

/// "<where>: <field> = <value> <requirement>".
inline std::string message(std::string_view where, std::string_view field, double value,
                           std::string_view requirement) {
  std::string m(where);
  m += ": ";
  m += field;
  m += " = ";
  m += num(value);
  m += ' ';
  m += requirement;
  return m;
}

/// Throws Error(message(where, field, value, requirement)) unless ok.
template <typename Error = ConfigError>
void that(bool ok, std::string_view where, std::string_view field, double value,
          std::string_view requirement) {
  if (!ok) throw Error(message(where, field, value, requirement));
}

/// v is finite.
template <typename Error = ConfigError>
void finite(double v, std::string_view where, std::string_view field) {
  that<Error>(std::isfinite(v), where, field, v, "is not finite");
}

/// v is finite and > 0.
template <typename Error = ConfigError>
void positive(double v, std::string_view where, std::string_view field) {
  that<Error>(std::isfinite(v) && v > 0.0, where, field, v, "must be finite and > 0");
}

/// v is finite and >= 0.
template <typename Error = ConfigError>
void nonNegative(double v, std::string_view where, std::string_view field) {
  that<Error>(std::isfinite(v) && v >= 0.0, where, field, v, "must be finite and >= 0");
}

/// v is finite and in [lo, hi].
template <typename Error = ConfigError>
void inRange(double v, double lo, double hi, std::string_view where, std::string_view field) {
  that<Error>(std::isfinite(v) && v >= lo && v <= hi, where, field, v,
              "must be in [" + num(lo) + ", " + num(hi) + "]");
}

}  // namespace sngnn2d::check
