// Slice rendering on hand-made meshes: material names read back from the writers' field data,
// the in-memory view equals the file read back, cut cells against brute force (pixel colours
// are checked with an independent PNG decoder in e2e_render.py).
#include <catch2/catch.hpp>

#include <filesystem>
#include <set>

#include "hulk/common/error.hpp"
#include "hulk/io/read_mesh.hpp"
#include "hulk/io/vtk.hpp"
#include "hulk/io/vtu.hpp"
#include "hulk/render/plot.hpp"
#include "hulk/render/slice.hpp"
#include "io_test_common.hpp"

using namespace hulk;

namespace {
std::filesystem::path dir() { return iotest::work_dir("test_render"); }

HexMesh named_mesh() {
  HexMesh m = iotest::sample_mesh(false);
  return HexMesh(m.forest(), m.material(), {}, {{1, "lower layer & <sand>"}, {2, "sphere \"quoted\""}, {3, "upper%3"}});
}
}  // namespace

TEST_CASE("material names survive VTU and legacy VTK field data, spaces and markup included") {
  HexMesh m = named_mesh();
  io::write_vtu((dir() / "names.vtu").string(), m);
  io::write_vtk((dir() / "names.vtk").string(), m);
  const std::map<int, std::string> want{{1, "lower layer & <sand>"}, {2, "sphere \"quoted\""}, {3, "upper%3"}};
  for (const char* f : {"names.vtu", "names.vtk"}) {
    INFO(f);
    io::ReadMesh r = io::read_mesh((dir() / f).string());
    CHECK(r.material_names == want);
  }
  io::ReadMesh view = io::read_mesh_view(m, "memory");
  io::ReadMesh back = io::read_mesh((dir() / "names.vtu").string());
  CHECK(view.points == back.points);
  CHECK(view.hex == back.hex);
  CHECK(view.material == back.material);
  CHECK(view.material_names == back.material_names);
}

TEST_CASE("a slice cuts the cells whose half-open extent holds the plane, once each") {
  HexMesh m = iotest::sample_mesh(false);
  io::ReadMesh r = io::read_mesh_view(m, "sample");
  for (int axis = 0; axis < 3; ++axis)
    for (double f : {0.0, 0.37, 0.5, 1.0}) {
      const Box3 box = m.forest().box();
      const double value = box.lo[axis] + f * (box.hi[axis] - box.lo[axis]);
      std::size_t brute = 0;
      double area = 0;
      for (std::size_t c = 0; c < m.num_cells(); ++c) {
        const Box3 b = m.cell_box(c);
        if ((b.lo[axis] <= value && value < b.hi[axis]) || (f == 1.0 && b.hi[axis] == value)) {
          ++brute;
          area += (b.hi[(axis + 1) % 3] - b.lo[(axis + 1) % 3]) * (b.hi[(axis + 2) % 3] - b.lo[(axis + 2) % 3]);
        }
      }
      render::SliceOptions so;
      so.image = {400, 300, render::ImageFormat::Png};
      const auto d = render::render_slice(r, {axis, value}, so, (dir() / "cut.png").string());
      INFO("axis " << axis << " value " << value);
      CHECK(d.cells_cut == brute);
      // The cut cells tile the plane's rectangle of the box: no cell counted twice or missed.
      const double plane = (box.hi[(axis + 1) % 3] - box.lo[(axis + 1) % 3]) * (box.hi[(axis + 2) % 3] - box.lo[(axis + 2) % 3]);
      CHECK(area == Approx(plane).epsilon(1e-12));
      CHECK(d.not_boxes == 0);
      std::size_t legend_cells = 0;
      for (const auto& e : d.legend) legend_cells += e.cells;
      CHECK(legend_cells == brute);
      // Equal scale on both axes and the box corners at the plot rectangle's corners.
      const auto p0 = d.pixel(d.u_range[0], d.v_range[0]);
      const auto p1 = d.pixel(d.u_range[1], d.v_range[1]);
      CHECK(p0[0] == Approx(d.plot[0]));
      CHECK(p0[1] == Approx(d.plot[1] + d.plot[3]));
      CHECK(p1[0] == Approx(d.plot[0] + d.plot[2]));
      CHECK(p1[1] == Approx(d.plot[1]));
    }
}

TEST_CASE("slices and images that cannot be drawn are refused with a clear error") {
  HexMesh m = iotest::sample_mesh(false);
  io::ReadMesh r = io::read_mesh_view(m, "sample");
  render::SliceOptions so;
  const std::string out = (dir() / "never.png").string();
  std::filesystem::remove(out);
  CHECK_THROWS_WITH(render::render_slice(r, {2, 100.0}, so, out), Catch::Contains("misses the mesh"));
  CHECK_FALSE(std::filesystem::exists(out));
  CHECK_THROWS_AS(render::parse_slice("q=1"), InputError);
  CHECK_THROWS_AS(render::parse_slice("y=1e999"), InputError);
  CHECK_THROWS_AS(render::parse_slice("y=1.5x"), InputError);
  CHECK(render::parse_slice("Z=-2.5").axis == 2);
  CHECK(render::parse_slice("x=3").value == 3.0);
  render::ImageOptions io;
  CHECK_THROWS_AS(render::parse_size("12x5000000", io), InputError);
  CHECK_THROWS_AS(render::parse_size("800x600x2", io), InputError);
  render::parse_size("640x480", io);
  CHECK((io.width == 640 && io.height == 480));
  CHECK(render::format_from_path("A.SVG") == render::ImageFormat::Svg);
  CHECK_THROWS_AS(render::format_from_path("a.jpg"), InputError);
}

TEST_CASE("formation colours are distinct and the background is grey") {
  std::map<int, std::string> names{{0, "background"}};
  for (int i = 1; i <= 40; ++i) names[i] = "f" + std::to_string(i);
  const auto colours = render::material_colours(names);
  CHECK(colours.at(0) == render::background_colour());
  std::set<std::string> seen;
  for (const auto& [id, c] : colours) seen.insert(c.hex());
  CHECK(seen.size() == names.size());
}

TEST_CASE("uniform refinement from the same start is cells(0) x 8^cycle") {
  nlohmann::json report = {{"cycles", {{{"cycle", 0}, {"cells", 96}}, {{"cycle", 1}, {"cells", 300}}, {{"cycle", 2}, {"cells", 900}}}}};
  CHECK(render::uniform_refinement_cells(report) == std::vector<double>{96, 768, 6144});
  CHECK_THROWS_AS(render::uniform_refinement_cells(nlohmann::json::object()), InputError);
}
