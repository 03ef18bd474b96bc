// PFLOTRAN explicit unstructured grid writer (see pflotran.hpp).
#include "hulk/io/pflotran.hpp"

#include "hulk/common/error.hpp"
#include "hulk/hexmesh/hexmesh.hpp"
#include "mesh_common.hpp"

namespace hulk::io {

std::string pflotran_material_path(const std::string& uge_path) {
  std::string stem = uge_path;
  const auto slash = stem.find_last_of('/');
  const auto dot = stem.find_last_of('.');
  if (dot != std::string::npos && (slash == std::string::npos || dot > slash)) stem.resize(dot);
  return stem + "_materials.txt";
}

void write_pflotran(const std::string& path, const HexMesh& mesh, const WriteOptions& opts) {
  using detail::fmt_double;
  for (const Material& m : mesh.materials())
    if (m.id < 0)
      throw ModelError("PFLOTRAN output '" + path + "': material '" + m.name + "' has negative id " +
                       std::to_string(m.id));
  const std::size_t nc = mesh.num_cells();
  const std::string mat_path = pflotran_material_path(path);
  AtomicFile uge(path, opts.fail_after_bytes);
  AtomicFile mat(mat_path, opts.fail_after_bytes);
  std::string line;
  uge.write("CELLS " + std::to_string(nc) + "\n");
  for (std::size_t c = 0; c < nc; ++c) {
    const Vec3 p = mesh.cell_centre(c);
    line = std::to_string(c + 1) + " " + fmt_double(p.x) + " " + fmt_double(p.y) + " " +
           fmt_double(p.z) + " " + fmt_double(mesh.cell_volume(c)) + "\n";
    uge.write(line);
    mat.write(std::to_string(c + 1) + " " + std::to_string(mesh.material()[c]) + "\n");
  }
  std::size_t m = 0;
  mesh.for_each_face_connection([&](const FaceConnection&) { ++m; });
  uge.write("CONNECTIONS " + std::to_string(m) + "\n");
  mesh.for_each_face_connection([&](const FaceConnection& f) {
    line = std::to_string(std::size_t(f.low) + 1) + " " + std::to_string(std::size_t(f.high) + 1) +
           " " + fmt_double(f.centre.x) + " " + fmt_double(f.centre.y) + " " +
           fmt_double(f.centre.z) + " " + fmt_double(f.area) + "\n";
    uge.write(line);
  });
  mat.commit();
  uge.commit();
}

}  // namespace hulk::io
