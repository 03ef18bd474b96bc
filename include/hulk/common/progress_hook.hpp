// How library code reports progress of a long step without knowing who shows it.
#pragma once
#include <cstddef>
#include <functional>
#include <string>

namespace hulk {

// "step: done of total" (total 0: unknown). May be called from several threads at once.
using ProgressHook = std::function<void(const std::string& step, std::size_t done, std::size_t total)>;

}  // namespace hulk
