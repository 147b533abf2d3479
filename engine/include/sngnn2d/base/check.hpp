// Validation helpers: the one way a setting or input field is checked and reported. Each failure
// throws Error (default ConfigError) with the message "<where>: <field> = <value> <requirement>",
// e.g. "SimulatorConfig: dt_s = -0.1 must be finite and > 0".
#pragma once

#include <array>
#include <charconv>
#include <cmath>
#include <string>
#include <string_view>

#include "sngnn2d/errors.hpp"

namespace sngnn2d::check {

/// A number as messages print it: the shortest of "%.6g" .. "%.17g" that reads back as the same
/// double ("0.0001", not "0.00010000000000000000479"; "100.00000001", not "100"), "nan", "inf",
/// "-inf". Locale-independent.
inline std::string num(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  std::array<char, 64> buffer{};
  char* end = buffer.data();
  for (int precision = 6; precision <= 17; ++precision) {
    const auto written = std::to_chars(buffer.data(), buffer.data() + buffer.size(), v,
                                       std::chars_format::general, precision);
    end = written.ptr;
    double parsed = 0.0;
    const auto read = std::from_chars(buffer.data(), end, parsed);
    if (read.ec == std::errc{} && parsed == v) break;
  }
  return std::string(buffer.data(), end);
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
