// The points file of `classify`: CSV `x,y,z` or whitespace-separated, one point per line,
// '#' comments, an optional header line.
#pragma once
#include <string>
#include <string_view>
#include <vector>

#include "hulk/common/geometry.hpp"

namespace hulk::io {

// Throws InputError naming `name` and the line on anything but three finite numbers a line.
std::vector<Vec3> parse_points(std::string_view text, const std::string& name);

}  // namespace hulk::io
