// Which shells of a soup lie inside which: the depth decides the orientation a shell must have
// (even depth: outward, positive volume; odd depth: a cavity, negative). Exact: CGAL
// Side_of_triangle_mesh with the exact-predicates kernel, candidates pruned by boxes.
#pragma once
#include <cstdint>
#include <memory>
#include <vector>

#include "hulk/common/geometry.hpp"

namespace hulk::soup {

struct ShellNesting {
  std::vector<int> depth;  // per shell: how many closed shells strictly contain it
  // False when some shell could not serve as a container (not a closed polygon mesh) or a
  // shell touches a container at every vertex: depths are then lower bounds, not decided.
  bool decided = true;
};
// shell[t] in [0, shells) or kNoShell (left out).
ShellNesting shell_nesting(const std::vector<Vec3>& points, const std::vector<Tri>& tris,
                           const std::vector<std::uint32_t>& shell, std::size_t shells);

// Exact point-in-closed-surface test on a subset of a soup's triangles (all if empty).
class InsideTester {
 public:
  InsideTester(const std::vector<Vec3>& points, const std::vector<Tri>& tris,
               const std::vector<std::uint32_t>& subset);
  ~InsideTester();
  InsideTester(const InsideTester&) = delete;
  InsideTester& operator=(const InsideTester&) = delete;
  bool ok() const;          // the triangles formed a closed polygon mesh the test accepts
  int side(Vec3 p) const;   // +1 strictly inside, 0 on the surface, -1 strictly outside
  const Box3& bbox() const { return box_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  Box3 box_;
};

}  // namespace hulk::soup
