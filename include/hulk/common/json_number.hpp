// Checked numbers from JSON documents (manifests, option objects): nlohmann's get<int>() casts
// any double (1e20, 1.7, -7 into unsigned) without a word; these refuse instead.
#pragma once
#include <cmath>
#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "hulk/common/error.hpp"

namespace hulk {

// An integer in [lo, hi]: a JSON integer, or a double with an integral value. InputError
// naming `what` otherwise.
inline std::int64_t json_integer(const nlohmann::json& v, std::int64_t lo, std::int64_t hi, const std::string& what) {
  const std::string range = " (expected an integer in " + std::to_string(lo) + ".." + std::to_string(hi) + ")";
  if (v.is_number_unsigned()) {
    const auto u = v.get<std::uint64_t>();
    if (u > static_cast<std::uint64_t>(hi)) throw InputError(what + ": " + v.dump() + " is out of range" + range);
    return static_cast<std::int64_t>(u);
  }
  if (v.is_number_integer()) {
    const auto i = v.get<std::int64_t>();
    if (i < lo || i > hi) throw InputError(what + ": " + v.dump() + " is out of range" + range);
    return i;
  }
  if (v.is_number_float()) {
    const double d = v.get<double>();
    if (!(d == std::floor(d)) || !(d >= static_cast<double>(lo)) || !(d <= static_cast<double>(hi)))
      throw InputError(what + ": " + v.dump() + " is not an integer in range" + range);
    return static_cast<std::int64_t>(d);
  }
  throw InputError(what + ": " + v.dump() + " is not a number" + range);
}

// A finite double in [lo, hi].
inline double json_real(const nlohmann::json& v, double lo, double hi, const std::string& what) {
  if (!v.is_number()) throw InputError(what + ": " + v.dump() + " is not a number");
  const double d = v.get<double>();
  if (!std::isfinite(d) || d < lo || d > hi)
    throw InputError(what + ": " + v.dump() + " is out of range (expected " + std::to_string(lo) + ".." +
                     std::to_string(hi) + ")");
  return d;
}

}  // namespace hulk
