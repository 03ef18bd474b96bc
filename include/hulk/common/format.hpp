// Number formatting shared by the printed tables and the pictures.
#pragma once
#include <cstddef>
#include <string>

namespace hulk {

// Thousands separators: 586148 -> "586,148".
inline std::string grouped(std::size_t n) {
  std::string s = std::to_string(n);
  for (int i = static_cast<int>(s.size()) - 3; i > 0; i -= 3) s.insert(static_cast<std::size_t>(i), ",");
  return s;
}

}  // namespace hulk
