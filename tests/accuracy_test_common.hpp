// What the accuracy and selection tests share: the paper strategy's mesh of a model.
#pragma once
#include <cstddef>

#include "hulk/mesh/mesher.hpp"
#include "hulk/model/model.hpp"

namespace hulk::test {

// The paper strategy's mesh of a model: about `cells` background cells, `cycles` cycles.
inline MeshResult paper_mesh(const Model& model, std::size_t cells, int cycles) {
  MeshOptions opt;
  opt.strategy = Strategy::Paper;
  opt.cells = cells;
  opt.cycles = cycles;
  return run_mesher(model, opt);
}

}  // namespace hulk::test
