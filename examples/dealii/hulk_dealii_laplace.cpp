// hulk_dealii_laplace: rebuilds a hulk-robust mesh in deal.II and solves a Laplace test on it.
//
//   hulk-robust mesh MODEL.json -o NAME.dealii
//   hulk_dealii_laplace NAME.dealii [OUT.vtu]
//   hulk_dealii_laplace --vtk NAME.vtk      (hulk-robust mesh ... -o NAME.vtk --vtk-legacy 3.0)
//
// The --vtk form only reads a legacy VTK file with GridIn::read_vtk and prints the cell count and
// the cells per material id: the check that deal.II reads our VTK. That mesh is flat (deal.II sees
// no hierarchy, hanging nodes stay unconnected); the .dealii route below is the one for FE.
//
// 1. Reads NAME.dealii (format: include/hulk/io/dealii.hpp): the box, the NX x NY x NZ roots and
//    the leaves (level, position on that level's lattice, material id).
// 2. Makes the roots with GridGenerator::subdivided_hyper_rectangle and refines, level by level,
//    every active cell that is an ancestor of a leaf, until none is (then the active cells are
//    the leaves, or finer where deal.II insists, see below).
//    Smoothing is off (MeshSmoothing::none): deal.II then refines only what is asked, apart from
//    the rules its 3D triangulation always keeps: at most one level between cells sharing a face
//    or an edge. A vertex-balanced file (hulk's default) satisfies both: the active cells are
//    exactly the leaves. A face-balanced one may have two levels across an edge; deal.II then
//    refines that leaf itself, and the program says how many leaves it refined further (their
//    children keep the leaf's material, so the material of every point is unchanged). An active
//    cell inside no leaf is an error.
// 3. Q1 elements, hanging-node constraints (DoFTools::make_hanging_node_constraints), u = 0 on
//    x = xmin, u = 1 on x = xmax, natural conditions elsewhere: -div(grad u) = 0. The exact
//    solution (x - xmin) / (xmax - xmin) is in the Q1 space, so the nodal error is solver and
//    rounding error only, unless the mesh or the constraints are wrong.
// 4. Prints the active cell count, cells per material and, as the last line, "max error E"
//    (max over all nodes, hanging ones included); writes OUT.vtu (default: NAME_dealii.vtu) with
//    the active cells, cell data MaterialIDs and level, and the solution u, for
//    `hulk-robust compare NAME.vtu OUT.vtu`.
// Exit codes: 0 done, 1 an active cell lies in no leaf, 2 unreadable input or output failure.
#include <deal.II/base/quadrature_lib.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/fe/mapping_q1.h>
#include <deal.II/grid/grid_generator.h>
#include <deal.II/grid/grid_in.h>
#include <deal.II/grid/tria.h>
#include <deal.II/lac/affine_constraints.h>
#include <deal.II/lac/dynamic_sparsity_pattern.h>
#include <deal.II/lac/precondition.h>
#include <deal.II/lac/solver_cg.h>
#include <deal.II/lac/sparse_matrix.h>
#include <deal.II/lac/vector.h>
#include <deal.II/numerics/vector_tools.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <vector>

using namespace dealii;

namespace {

// A cell of the hierarchy: level and position on that level's lattice (whole box).
struct Key {
  unsigned level;
  std::uint32_t i, j, k;
  bool operator==(const Key& o) const { return level == o.level && i == o.i && j == o.j && k == o.k; }
};
struct KeyHash {
  std::size_t operator()(const Key& q) const {
    std::uint64_t h = q.level * 0x9E3779B97F4A7C15ull;
    for (std::uint64_t v : {q.i, q.j, q.k}) h = (h ^ v) * 0xC2B2AE3D27D4EB4Full;
    return std::size_t(h ^ (h >> 31));
  }
};

struct Hierarchy {
  Point<3> lo, hi;
  unsigned roots[3] = {0, 0, 0};
  std::string balance;
  std::map<unsigned, std::string> names;
  std::unordered_map<Key, unsigned, KeyHash> leaves;  // leaf -> material id
};

struct BadInput : std::runtime_error {
  using std::runtime_error::runtime_error;
};

Hierarchy read_hierarchy(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw BadInput(path + ": cannot open");
  Hierarchy h;
  std::string line, word;
  std::size_t lineno = 0, nmat = 0, nleaves = 0;
  bool header = false;
  auto fail = [&](const std::string& what) {
    throw BadInput(path + ":" + std::to_string(lineno) + ": " + what);
  };
  auto next = [&]() {
    while (std::getline(in, line)) {
      ++lineno;
      if (!line.empty() && line[0] != '#') return true;
    }
    return false;
  };
  while (next()) {
    std::istringstream s(line);
    s >> word;
    if (word == "hulk-dealii") {
      int version = 0;
      if (!(s >> version) || version != 1) fail("unsupported version (this program reads 1)");
      header = true;
    } else if (!header) {
      fail("not a hulk-robust .dealii file (no 'hulk-dealii 1' line)");
    } else if (word == "box") {
      for (int a = 0; a < 3; ++a) s >> h.lo[a];
      for (int a = 0; a < 3; ++a) s >> h.hi[a];
      if (!s || !(h.lo[0] < h.hi[0] && h.lo[1] < h.hi[1] && h.lo[2] < h.hi[2])) fail("bad box");
    } else if (word == "roots") {
      if (!(s >> h.roots[0] >> h.roots[1] >> h.roots[2]) || !h.roots[0] || !h.roots[1] || !h.roots[2])
        fail("bad roots");
    } else if (word == "balance") {
      s >> h.balance;
    } else if (word == "materials") {
      if (!(s >> nmat)) fail("bad materials count");
      for (std::size_t m = 0; m < nmat; ++m) {
        if (!next()) fail("file ends inside the materials");
        std::istringstream t(line);
        unsigned id;
        if (!(t >> id)) fail("bad material line");
        std::string name;
        std::getline(t >> std::ws, name);
        h.names[id] = name;
      }
    } else if (word == "leaves") {
      if (!(s >> nleaves) || !h.roots[0]) fail("bad leaves count, or leaves before roots");
      h.leaves.reserve(nleaves);
      for (std::size_t n = 0; n < nleaves; ++n) {
        if (!next()) fail("file ends after " + std::to_string(n) + " of " + std::to_string(nleaves) + " leaves");
        std::istringstream t(line);
        Key q;
        unsigned mat;
        if (!(t >> q.level >> q.i >> q.j >> q.k >> mat) || q.level > 30) fail("bad leaf line");
        if (q.i >> q.level >= h.roots[0] || q.j >> q.level >= h.roots[1] || q.k >> q.level >= h.roots[2])
          fail("leaf outside the roots");
        if (!h.leaves.emplace(q, mat).second) fail("duplicate leaf");
      }
    } else {
      fail("unknown record '" + word + "'");
    }
  }
  if (!header || h.leaves.empty()) throw BadInput(path + ": no leaves");
  return h;
}

// The hierarchy key of a deal.II cell, from its level and centre (exact integers: the centre
// lies half a cell away from every lattice plane, so rounding cannot move it across one).
Key key_of(const Hierarchy& h, const Triangulation<3>::cell_iterator& cell) {
  const unsigned l = unsigned(cell->level());
  const Point<3> c = cell->center();
  std::uint32_t ijk[3];
  for (int a = 0; a < 3; ++a) {
    const double n = double(h.roots[a]) * double(std::uint64_t(1) << l);
    ijk[a] = std::uint32_t(std::floor((c[a] - h.lo[a]) / (h.hi[a] - h.lo[a]) * n));
  }
  return {l, ijk[0], ijk[1], ijk[2]};
}

// Refines the roots until no active cell is an ancestor of a leaf. Returns how many leaves
// deal.II refined further on its own (0 for a vertex-balanced file, see below), or -1 with a
// message when an active cell lies in no leaf. `material` gets each active cell's material: its
// own, or that of the leaf it lies in.
long rebuild(const Hierarchy& h, Triangulation<3>& tria, std::vector<unsigned>& material) {
  GridGenerator::subdivided_hyper_rectangle(tria, {h.roots[0], h.roots[1], h.roots[2]}, h.lo, h.hi,
                                            /*colorize: x faces get boundary ids 0, 1*/ true);
  std::unordered_set<Key, KeyHash> parents;
  for (const auto& [q, m] : h.leaves)
    for (unsigned l = 0; l < q.level; ++l) {
      const unsigned s = q.level - l;
      parents.insert({l, q.i >> s, q.j >> s, q.k >> s});
    }
  for (;;) {
    std::size_t flagged = 0;
    for (const auto& cell : tria.active_cell_iterators())
      if (parents.count(key_of(h, cell))) cell->set_refine_flag(), ++flagged;
    if (!flagged) break;
    tria.execute_coarsening_and_refinement();
  }
  // deal.II's 3D triangulation keeps at most one level between cells that share an edge, even
  // with smoothing off; a face-balanced file may have two there, and deal.II then refines the
  // coarser leaf itself. Such cells lie inside one of our leaves and take its material.
  std::unordered_set<Key, KeyHash> refined_further;
  std::size_t lost = 0;
  material.clear();
  for (const auto& cell : tria.active_cell_iterators()) {
    Triangulation<3>::cell_iterator c = cell;
    auto it = h.leaves.find(key_of(h, c));
    while (it == h.leaves.end() && c->level() > 0) {
      c = c->parent();
      it = h.leaves.find(key_of(h, c));
    }
    if (it == h.leaves.end()) {
      if (lost++ < 5)
        std::cerr << "active cell at level " << cell->level() << " centre " << cell->center()
                  << " lies in no leaf of the file\n";
      continue;
    }
    if (c != Triangulation<3>::cell_iterator(cell)) refined_further.insert(it->first);
    cell->set_material_id(it->second);
    material.push_back(it->second);
  }
  if (lost) {
    std::cerr << "error: " << lost << " active cells lie in no leaf of the file\n";
    return -1;
  }
  return long(refined_further.size());
}

// -div(grad u) = 0, u = 0 on x = xmin (boundary id 0), u = 1 on x = xmax (id 1); returns the
// nodal solution and the largest nodal deviation from (x - xmin) / (xmax - xmin).
double solve_laplace(const Hierarchy& h, const Triangulation<3>& tria, DoFHandler<3>& dof,
                     Vector<double>& u, unsigned& iterations) {
  const FE_Q<3> fe(1);
  dof.reinit(tria);
  dof.distribute_dofs(fe);
  AffineConstraints<double> constraints;
  DoFTools::make_hanging_node_constraints(dof, constraints);
  VectorTools::interpolate_boundary_values(dof, 0, Functions::ZeroFunction<3>(), constraints);
  VectorTools::interpolate_boundary_values(dof, 1, Functions::ConstantFunction<3>(1.0), constraints);
  constraints.close();

  DynamicSparsityPattern dsp(dof.n_dofs());
  DoFTools::make_sparsity_pattern(dof, dsp, constraints, false);
  SparsityPattern pattern;
  pattern.copy_from(dsp);
  SparseMatrix<double> A(pattern);
  Vector<double> rhs(dof.n_dofs());
  u.reinit(dof.n_dofs());

  const QGauss<3> quad(2);
  FEValues<3> fv(fe, quad, update_gradients | update_JxW_values);
  FullMatrix<double> local(fe.n_dofs_per_cell(), fe.n_dofs_per_cell());
  Vector<double> local_rhs(fe.n_dofs_per_cell());
  std::vector<types::global_dof_index> ids(fe.n_dofs_per_cell());
  for (const auto& cell : dof.active_cell_iterators()) {
    fv.reinit(cell);
    local = 0;
    local_rhs = 0;
    for (unsigned q = 0; q < quad.size(); ++q)
      for (unsigned i = 0; i < fe.n_dofs_per_cell(); ++i)
        for (unsigned j = 0; j < fe.n_dofs_per_cell(); ++j)
          local(i, j) += fv.shape_grad(i, q) * fv.shape_grad(j, q) * fv.JxW(q);
    cell->get_dof_indices(ids);
    constraints.distribute_local_to_global(local, local_rhs, ids, A, rhs);
  }

  // Tight tolerance: the exact answer is in the space, so what is left is the solver's error.
  SolverControl control(20000, 1e-14 * rhs.l2_norm());
  SolverCG<Vector<double>> cg(control);
  PreconditionSSOR<SparseMatrix<double>> ssor;
  ssor.initialize(A, 1.2);
  cg.solve(A, u, rhs, ssor);
  constraints.distribute(u);
  iterations = control.last_step();

  std::vector<Point<3>> where(dof.n_dofs());
  DoFTools::map_dofs_to_support_points(MappingQ1<3>(), dof, where);
  double err = 0;
  for (std::size_t i = 0; i < where.size(); ++i)
    err = std::max(err, std::abs(u[i] - (where[i][0] - h.lo[0]) / (h.hi[0] - h.lo[0])));
  return err;
}

// ASCII VTU of the active cells: shared vertices, VTK hexahedra, MaterialIDs, level, u.
void write_vtu(const std::string& path, const Triangulation<3>& tria, const DoFHandler<3>& dof,
               const Vector<double>& u, const std::vector<unsigned>& material) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error(path + ": cannot write");
  const auto& vertices = tria.get_vertices();
  std::vector<double> value(vertices.size(), 0.0);
  for (const auto& cell : dof.active_cell_iterators())
    for (unsigned v = 0; v < 8; ++v) value[cell->vertex_index(v)] = u[cell->vertex_dof_index(v, 0)];
  out << std::setprecision(17);
  out << "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\">\n"
      << "<UnstructuredGrid>\n<Piece NumberOfPoints=\"" << vertices.size() << "\" NumberOfCells=\""
      << tria.n_active_cells() << "\">\n<Points>\n"
      << "<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (const auto& p : vertices) out << p[0] << ' ' << p[1] << ' ' << p[2] << '\n';
  out << "</DataArray>\n</Points>\n<Cells>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
  // deal.II numbers hex vertices lexicographically (x fastest); VTK goes round each face.
  static constexpr unsigned vtk_from_dealii[8] = {0, 1, 3, 2, 4, 5, 7, 6};
  for (const auto& cell : tria.active_cell_iterators()) {
    for (unsigned v : vtk_from_dealii) out << cell->vertex_index(v) << ' ';
    out << '\n';
  }
  out << "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
  for (std::size_t c = 1; c <= tria.n_active_cells(); ++c) out << 8 * c << '\n';
  out << "</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
  for (std::size_t c = 0; c < tria.n_active_cells(); ++c) out << "12\n";
  out << "</DataArray>\n</Cells>\n<CellData>\n<DataArray type=\"Int32\" Name=\"MaterialIDs\" format=\"ascii\">\n";
  for (unsigned m : material) out << m << '\n';
  out << "</DataArray>\n<DataArray type=\"Int32\" Name=\"level\" format=\"ascii\">\n";
  for (const auto& cell : tria.active_cell_iterators()) out << cell->level() << '\n';
  out << "</DataArray>\n</CellData>\n<PointData>\n<DataArray type=\"Float64\" Name=\"u\" format=\"ascii\">\n";
  for (double v : value) out << v << '\n';
  out << "</DataArray>\n</PointData>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n";
  if (!out) throw std::runtime_error(path + ": write failed");
}

void print_materials(const std::map<unsigned, std::size_t>& per_material,
                     const std::map<unsigned, std::string>& names) {
  for (const auto& [m, n] : per_material) {
    const auto it = names.find(m);
    std::cout << "material " << m << " " << (it == names.end() ? std::string("?") : it->second)
              << ": " << n << " cells\n";
  }
}

int read_vtk_only(const std::string& path) {
  Triangulation<3> tria;
  GridIn<3> in;
  in.attach_triangulation(tria);
  std::ifstream f(path);
  if (!f) {
    std::cerr << "error: " << path << ": cannot open\n";
    return 2;
  }
  try {
    in.read_vtk(f);
  } catch (const std::exception& e) {
    std::cerr << "error: GridIn::read_vtk refused " << path << ": " << e.what() << "\n";
    return 2;
  }
  std::map<unsigned, std::size_t> per_material;
  for (const auto& cell : tria.active_cell_iterators()) ++per_material[cell->material_id()];
  std::cout << "GridIn::read_vtk " << path << ": " << tria.n_active_cells() << " cells, "
            << tria.n_vertices() << " vertices\n";
  print_materials(per_material, {});
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 3 && std::string(argv[1]) == "--vtk") return read_vtk_only(argv[2]);
  if (argc < 2 || argc > 3) {
    std::cerr << "usage: hulk_dealii_laplace NAME.dealii [OUT.vtu]\n"
                 "       hulk_dealii_laplace --vtk NAME.vtk\n";
    return 2;
  }
  const std::string in = argv[1];
  std::string out = argc == 3 ? argv[2] : in;
  if (argc == 2) {
    if (out.size() > 7 && out.compare(out.size() - 7, 7, ".dealii") == 0) out.resize(out.size() - 7);
    out += "_dealii.vtu";
  }
  Hierarchy h;
  try {
    h = read_hierarchy(in);
  } catch (const BadInput& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  }
  std::cout << "read " << in << ": roots " << h.roots[0] << "x" << h.roots[1] << "x" << h.roots[2]
            << ", " << h.leaves.size() << " leaves, balance " << h.balance << "\n";
  Triangulation<3> tria(Triangulation<3>::MeshSmoothing::none);
  std::vector<unsigned> material;
  const long refined_further = rebuild(h, tria, material);
  if (refined_further < 0) return 1;
  std::cout << "active cells " << tria.n_active_cells() << " (levels 0.." << tria.n_levels() - 1
            << "; leaves in the file " << h.leaves.size() << ")\n";
  if (refined_further)
    std::cout << "deal.II refined " << refined_further << " leaves further (its 3D triangulation "
              << "allows one level across edges; mesh with --balance vertex to keep the leaves)\n";
  else
    std::cout << "the active cells are exactly the leaves of the file\n";
  std::map<unsigned, std::size_t> per_material;
  for (unsigned m : material) ++per_material[m];
  print_materials(per_material, h.names);
  DoFHandler<3> dof;
  Vector<double> u;
  unsigned iterations = 0;
  const double err = solve_laplace(h, tria, dof, u, iterations);
  std::cout << "dofs " << dof.n_dofs() << ", CG iterations " << iterations << "\n";
  try {
    write_vtu(out, tria, dof, u, material);
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  }
  std::cout << "wrote " << out << "\n";
  std::cout << "max error " << std::setprecision(3) << err << "\n";
  return 0;
}
