// MFEM mesh v1.1 (.mesh): MFEM's format for a non-conforming mesh given by its leaves.
// File name: .mfem or .mesh (MFEM's own habit). meshio takes .mesh for Medit and its reader
// exits the interpreter on an MFEM file; .mfem is not claimed by meshio (it reports an unknown
// format instead), so prefer it when meshio-based tools look at the folder.
//
// Why v1.1 and not "MFEM NC mesh v1.0": NC v1.0 stores the whole refinement tree and is meant
// for MFEM's own save/restore; v1.1 is the plain element list (v1.0 layout) plus a
// `vertex_parents` section, which is all MFEM needs to find the hanging nodes: on load
// (NCMesh(const Mesh*, istream* vertex_parents)) the leaves become roots and each listed vertex
// is re-keyed under its parent pair before the elements register their edges and faces, so a
// coarse edge (a,b) whose midpoint m is listed as "m a b" becomes a master edge, and a coarse face
// whose centre is listed under a pair of opposite edge midpoints becomes a master face with four
// slave faces. The optional coarse_elements section is not written (the leaves are the roots, no
// derefinement below them), which also keeps drop-background meshes expressible.
//
// Layout: elements "attr 5 v0..v7" (CUBE, same corner order as VTK), attribute = material id
// (MFEM attributes are >= 1: ids < 1, the background 0, take the numbers after the largest id,
// see material_numbering.hpp; comment lines list every attribute); boundary "attr 3 v0..v3" (SQUARE, outward) with attributes 1..6 = xmin xmax
// ymin ymax zmin zmax and 7 = faces against dropped cells; vertex_parents: every hanging vertex,
// a mid-edge vertex under its edge's end points, a mid-face vertex under two opposite mid-edge
// vertices (one pair only, as MFEM requires); vertices with shortest round-trip coordinates.
// Needs 2:1 balance at vertices (at most one level between cells that share a point, the default
// --balance vertex); otherwise a hanging vertex is not an edge or face midpoint and ModelError is
// thrown. With dropped cells, a face centre whose opposite edge midpoints are not all mesh
// vertices gets no parents (MFEM then sees that face as unconnected).
#pragma once
#include <string>

#include "hulk/io/writer.hpp"

namespace hulk::io {

void write_mfem(const std::string& path, const HexMesh& mesh, const WriteOptions& opts = {});

}  // namespace hulk::io
