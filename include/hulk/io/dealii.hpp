// deal.II hierarchy (.dealii): the coarse grid and the leaves of the octree, so that a deal.II
// program can rebuild a Triangulation<3> whose active cells are exactly our leaves and handle
// the hanging nodes with constraints (examples/dealii/hulk_dealii_laplace.cpp does it).
//
// Why not a mesh file: deal.II's readers (GridIn: msh, ucd, vtk) take a flat coarse mesh, so a
// mesh with hanging nodes read that way is cracked at every level jump. deal.II's adaptive
// meshes are a coarse mesh plus refinements; this file gives both halves. The coarse mesh is a
// box cut into equal roots, which deal.II makes itself (GridGenerator::subdivided_hyper_rectangle)
// with the same vertices, so it needs no second file.
//
// Text, one record a line, '#' lines are comments (command line, layout reminder):
//   hulk-dealii 1
//   box XMIN YMIN ZMIN XMAX YMAX ZMAX          (shortest round-trip decimals)
//   roots NX NY NZ                             (the coarse grid: NX x NY x NZ equal boxes)
//   balance vertex|face                        (vertex: leaves sharing a point differ by at
//                                              most one level; face: only across faces)
//   materials K                                then K lines  ID NAME  (NAME to end of line)
//   leaves N                                   then N lines  LEVEL I J K MATERIAL
// A leaf of level l (0 = root) is the box [lo + I*h, lo + (I+1)*h] x ... with h = (hi - lo) /
// (N_axis * 2^l): I, J, K count level-l cells over the whole box (root = I >> l). Leaves are in
// the Morton order of the other writers (the same cell order as VTU). MATERIAL is the material
// id itself (deal.II material ids are unsigned, so negative ids are refused).
// Every leaf must be present: deal.II cannot remove a refined cell, so --drop-background is
// refused (drop cells by material id in the program instead).
// deal.II's 3D triangulation keeps at most one level across faces and edges: a vertex-balanced
// file rebuilds to exactly these leaves; in a face-balanced one deal.II refines the leaves that
// have an edge neighbour two levels finer (examples/dealii reports how many).
#pragma once
#include <string>

#include "hulk/io/writer.hpp"

namespace hulk::io {

void write_dealii(const std::string& path, const HexMesh& mesh, const WriteOptions& opts = {});

}  // namespace hulk::io
