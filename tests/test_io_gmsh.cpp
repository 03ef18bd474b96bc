// Gmsh MSH 4.1 ASCII and binary: parsed back by a reader written here, by meshio, and by
// `gmsh -check` when gmsh is installed.
#include <catch2/catch.hpp>

#include <cstring>
#include <map>

#include "hulk/io/gmsh.hpp"
#include "hulk/io/writer.hpp"
#include "io_test_common.hpp"

using namespace hulk;
using namespace iotest;

namespace {

struct Msh {
  std::map<std::pair<int, int>, std::string> names;  // (dim, tag) -> name
  std::map<int, int> volume_physical;                 // volume entity -> physical tag
  std::map<int, int> surface_physical;
  std::map<std::size_t, Vec3> nodes;
  struct Elem {
    int dim, entity, type;
    std::vector<std::size_t> nodes;
  };
  std::map<std::size_t, Elem> elems;
};

// Reads either flavour: `bin` numbers come as raw bytes, otherwise as text.
class Reader {
 public:
  explicit Reader(std::string s) : s_(std::move(s)) {}
  std::string line() {
    auto e = s_.find('\n', p_);
    std::string l = s_.substr(p_, e - p_);
    p_ = e + 1;
    return l;
  }
  void expect(const std::string& l) {
    std::string got = line();
    while (got.empty()) got = line();
    REQUIRE(got == l);
  }
  template <class T>
  T num() {
    if (bin) {
      T v;
      std::memcpy(&v, s_.data() + p_, sizeof v);
      p_ += sizeof v;
      return v;
    }
    while (std::isspace(static_cast<unsigned char>(s_[p_]))) ++p_;
    std::size_t used = 0;
    T v;
    if constexpr (std::is_floating_point_v<T>) v = T(std::stod(s_.substr(p_, 40), &used));
    else v = T(std::stoll(s_.substr(p_, 40), &used));
    p_ += used;
    return v;
  }
  bool bin = false;

 private:
  std::string s_;
  std::size_t p_ = 0;
};

Msh parse(const fs::path& file) {
  Msh m;
  Reader r(slurp(file));
  r.expect("$MeshFormat");
  const std::string fmt = r.line();
  REQUIRE((fmt == "4.1 0 8" || fmt == "4.1 1 8"));
  if (fmt == "4.1 1 8") {
    r.bin = true;
    REQUIRE(r.num<int>() == 1);
  }
  r.expect("$EndMeshFormat");
  r.expect("$PhysicalNames");
  const int nnames = std::stoi(r.line());
  for (int i = 0; i < nnames; ++i) {
    std::istringstream l(r.line());
    int dim, tag;
    std::string rest;
    l >> dim >> tag;
    std::getline(l, rest);
    m.names[{dim, tag}] = rest.substr(2, rest.size() - 3);
  }
  r.expect("$EndPhysicalNames");
  r.expect("$Entities");
  const auto np = r.num<std::size_t>(), nc = r.num<std::size_t>(), ns = r.num<std::size_t>(),
             nv = r.num<std::size_t>();
  REQUIRE(np + nc == 0);
  for (std::size_t k = 0; k < ns + nv; ++k) {
    const int tag = r.num<int>();
    for (int i = 0; i < 6; ++i) r.num<double>();
    REQUIRE(r.num<std::size_t>() == 1);
    const int phys = r.num<int>();
    REQUIRE(r.num<std::size_t>() == 0);
    (k < ns ? m.surface_physical : m.volume_physical)[tag] = phys;
  }
  r.expect("$EndEntities");
  r.expect("$Nodes");
  const auto nblocks = r.num<std::size_t>(), nnodes = r.num<std::size_t>();
  r.num<std::size_t>(), r.num<std::size_t>();
  for (std::size_t b = 0; b < nblocks; ++b) {
    r.num<int>(), r.num<int>();
    REQUIRE(r.num<int>() == 0);
    const auto n = r.num<std::size_t>();
    std::vector<std::size_t> tags(n);
    for (auto& t : tags) t = r.num<std::size_t>();
    for (auto t : tags) {
      Vec3 p;
      p.x = r.num<double>(), p.y = r.num<double>(), p.z = r.num<double>();
      m.nodes[t] = p;
    }
  }
  REQUIRE(m.nodes.size() == nnodes);
  r.expect("$EndNodes");
  r.expect("$Elements");
  const auto eblocks = r.num<std::size_t>(), nelem = r.num<std::size_t>();
  r.num<std::size_t>(), r.num<std::size_t>();
  for (std::size_t b = 0; b < eblocks; ++b) {
    Msh::Elem e;
    e.dim = r.num<int>(), e.entity = r.num<int>(), e.type = r.num<int>();
    const auto n = r.num<std::size_t>();
    const int per = e.type == 5 ? 8 : (e.type == 3 ? 4 : -1);
    REQUIRE(per > 0);
    for (std::size_t k = 0; k < n; ++k) {
      const auto tag = r.num<std::size_t>();
      e.nodes.resize(per);
      for (auto& v : e.nodes) v = r.num<std::size_t>();
      REQUIRE(m.elems.emplace(tag, e).second);
    }
  }
  REQUIRE(m.elems.size() == nelem);
  r.expect("$EndElements");
  return m;
}

const char* kMeshio = R"PY(
import json, sys
import numpy as np
import meshio
m = meshio.read(sys.argv[1])
out = {"points": int(len(m.points)), "cells": {}, "phys": {}}
for c in m.cells:
    out["cells"][c.type] = out["cells"].get(c.type, 0) + int(len(c.data))
phys = m.cell_data.get("gmsh:physical", [])
for c, p in zip(m.cells, phys):
    for v in np.asarray(p).reshape(-1):
        key = c.type + ":" + str(int(v))
        out["phys"][key] = out["phys"].get(key, 0) + 1
out["field"] = {k: [int(x) for x in np.asarray(v).reshape(-1)] for k, v in m.field_data.items()}
json.dump(out, open(sys.argv[2], "w"))
)PY";

}  // namespace

TEST_CASE("Gmsh 4.1 ASCII and binary parse back (own reader, meshio, gmsh -check)", "[io][gmsh]") {
  const bool have_gmsh = std::system("command -v gmsh > /dev/null 2>&1") == 0;
  for (bool drop : {false, true})
    for (bool binary : {false, true}) {
      HexMesh m = sample_mesh(drop, 2);
      const fs::path dir = work_dir("test_io_gmsh");
      const fs::path file = dir / (std::string(drop ? "drop" : "full") + (binary ? "_bin.msh" : ".msh"));
      io::WriteOptions o;
      if (binary) o.format = io::format_from_name("gmsh-binary");
      io::write_mesh(file.string(), m, o);
      const Msh g = parse(file);
      REQUIRE(g.nodes.size() == m.num_nodes());
      for (std::size_t v = 0; v < m.num_nodes(); ++v) REQUIRE(g.nodes.at(v + 1) == m.nodes()[v]);
      std::size_t hexes = 0, quads[8] = {0};
      std::map<int, std::size_t> per_material;
      for (auto& [tag, e] : g.elems) {
        if (e.type == 5) {
          const std::size_t c = tag - 1;
          ++hexes;
          const int phys = g.volume_physical.at(e.entity);
          REQUIRE(phys == io::gmsh_physical_tag(m, m.material()[c]));
          REQUIRE(g.names.at({3, phys}) == m.material_name(m.material()[c]));
          ++per_material[m.material()[c]];
          for (int k = 0; k < 8; ++k) REQUIRE(e.nodes[k] == m.hex(c)[k] + 1);
        } else {
          const int phys = g.surface_physical.at(e.entity);
          ++quads[phys];
          if (phys <= 6) {
            const int a = (phys - 1) / 2;
            const double side = phys % 2 ? m.forest().box().lo[a] : m.forest().box().hi[a];
            for (auto v : e.nodes) REQUIRE(g.nodes.at(v)[a] == side);
          }
        }
      }
      REQUIRE(hexes == m.num_cells());
      for (int s = 0; s < 6; ++s) {
        REQUIRE(g.names.at({2, s + 1}) == kBoxSideName[s]);
        std::size_t want = 0;
        for (auto& b : m.boundary()) want += b.face == s;
        REQUIRE(quads[s + 1] == want);
      }
      REQUIRE((quads[7] > 0) == drop);

      auto j = run_python(dir, "read_gmsh.py", kMeshio, file.string(), file.string() + ".json");
      REQUIRE(j["points"].get<std::size_t>() == m.num_nodes());
      REQUIRE(j["cells"]["hexahedron"].get<std::size_t>() == m.num_cells());
      for (auto& [mid, count] : per_material) {
        REQUIRE(j["phys"]["hexahedron:" + std::to_string(io::gmsh_physical_tag(m, mid))].get<std::size_t>() == count);
        REQUIRE(j["field"][m.material_name(mid)][0].get<int>() == io::gmsh_physical_tag(m, mid));
      }
      if (have_gmsh) {
        const std::string log = file.string() + ".check";
        const std::string cmd = "gmsh -check " + file.string() + " > " + log + " 2>&1";
        REQUIRE(std::system(cmd.c_str()) == 0);
        const std::string out = slurp(log);
        INFO(out);
        REQUIRE(out.find("Error") == std::string::npos);
        REQUIRE(out.find(std::to_string(g.elems.size()) + " elements") != std::string::npos);
        REQUIRE(out.find(std::to_string(m.num_nodes()) + " nodes") != std::string::npos);
      }
    }
  if (!have_gmsh) WARN("gmsh not installed: gmsh -check skipped");
}

TEST_CASE("Gmsh physical tags are the material ids; ids < 1 get the numbers after the largest", "[io][gmsh]") {
  Forest f(Box3{{0, 0, 0}, {3, 1, 1}}, 3, 1, 1, 2);
  std::vector<std::int32_t> mat{0, 5, -2};
  HexMesh m(f, mat, {}, {{0, "background"}, {5, "ore"}, {-2, "air"}});
  REQUIRE(io::gmsh_physical_tag(m, 5) == 5);
  REQUIRE(io::gmsh_physical_tag(m, -2) == 6);
  REQUIRE(io::gmsh_physical_tag(m, 0) == 7);
  const fs::path file = work_dir("test_io_gmsh") / "shift.msh";
  io::write_mesh(file.string(), m);
  const Msh g = parse(file);
  REQUIRE(g.names.at({3, 5}) == "ore");
  REQUIRE(g.names.at({3, 6}) == "air");
  REQUIRE(g.names.at({3, 7}) == "background");
  const std::string text = slurp(file);
  REQUIRE(text.find("material -2 (air) -> 6; material 0 (background) -> 7)\n$EndComments") != std::string::npos);
}
