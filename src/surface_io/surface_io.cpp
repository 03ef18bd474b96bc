// Format dispatch for surface files and the multi-file solid.
#include "hulk/surface_io/surface_io.hpp"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sys/stat.h>

#include "hulk/common/error.hpp"
#include "hulk/surface_io/gocad.hpp"
#include "surface_io_internal.hpp"

namespace hulk {
namespace surface_io {

std::string file_bytes(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) throw InputError(path + ": cannot open file: " + std::strerror(errno));
  if (!S_ISREG(st.st_mode)) throw InputError(path + ": not a regular file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open file: " + std::strerror(errno));
  std::string bytes(static_cast<std::size_t>(st.st_size), '\0');
  in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (static_cast<std::size_t>(in.gcount()) != bytes.size()) throw InputError(path + ": read failed");
  return bytes;
}

}  // namespace surface_io

namespace {

std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

}  // namespace

std::optional<SurfaceFormat> surface_format_of(const std::string& path) {
  const std::string ext = lower_extension(path);
  if (ext == ".stl") return SurfaceFormat::Stl;
  if (ext == ".off") return SurfaceFormat::Off;
  if (ext == ".obj") return SurfaceFormat::Obj;
  if (ext == ".ply") return SurfaceFormat::Ply;
  if (ext == ".ts") return SurfaceFormat::GocadTSurf;
  return std::nullopt;
}

const char* format_name(SurfaceFormat format) {
  switch (format) {
    case SurfaceFormat::Stl: return "STL";
    case SurfaceFormat::Off: return "OFF";
    case SurfaceFormat::Obj: return "OBJ";
    case SurfaceFormat::Ply: return "PLY";
    case SurfaceFormat::GocadTSurf: return "GOCAD TSurf";
  }
  return "?";
}

std::string surface_extensions() { return ".stl, .off, .obj, .ply, .ts"; }

TriangleSoup soup_of(const IndexedSurface& surface, const std::string& path) {
  TriangleSoup soup;
  soup.files = {path};
  soup.name = std::filesystem::path(path).stem().string();
  std::vector<Vec3> corners;
  corners.reserve(3 * surface.triangles.size());
  for (const Tri& t : surface.triangles)
    for (int k = 0; k < 3; ++k) corners.push_back(surface.points[t[k]]);
  weld_into(soup, corners);
  return soup;
}

TriangleSoup read_surface_bytes(std::string_view bytes, SurfaceFormat format, const std::string& name) {
  if (bytes.empty()) throw InputError(name + ": empty file");
  switch (format) {
    case SurfaceFormat::Off: return soup_of(surface_io::read_off(bytes, name), name);
    case SurfaceFormat::Obj: return soup_of(surface_io::read_obj(bytes, name), name);
    case SurfaceFormat::Ply: return soup_of(surface_io::read_ply(bytes, name), name);
    case SurfaceFormat::GocadTSurf: {
      // Every TFACE of every TSurf in the file is one surface.
      IndexedSurface all;
      for (const TSurf& ts : parse_tsurfs(bytes, name)) {
        auto base = static_cast<std::uint32_t>(all.points.size());
        all.points.insert(all.points.end(), ts.points.begin(), ts.points.end());
        for (const auto& face : ts.faces)
          for (const Tri& t : face) all.triangles.push_back({base + t[0], base + t[1], base + t[2]});
      }
      if (all.triangles.empty()) throw InputError(name + ": GOCAD TSurf file holds zero triangles");
      return soup_of(all, name);
    }
    case SurfaceFormat::Stl: break;
  }
  throw InputError(name + ": STL is read from a file (read_stl)");
}

TriangleSoup read_surface(const std::string& path) {
  auto format = surface_format_of(path);
  if (lower_extension(path) == ".ml")
    throw InputError(path + ": a GOCAD Model3d holds a whole model; give it as the model (mesh/check/classify MODEL.ml), "
                            "not as one solid");
  if (!format) {  // no known extension: STL, as before other formats were read
    try {
      return read_stl(path);
    } catch (const InputError& e) {
      throw InputError(std::string(e.what()) + " (read as STL: the extension is none of " + surface_extensions() + ")");
    }
  }
  if (*format == SurfaceFormat::Stl) return read_stl(path);
  return read_surface_bytes(surface_io::file_bytes(path), *format, path);
}

TriangleSoup read_solid(const std::string& name, const std::vector<std::string>& paths) {
  if (paths.empty()) throw InputError("solid '" + name + "': no files given");
  TriangleSoup soup = read_surface(paths[0]);
  for (std::size_t i = 1; i < paths.size(); ++i) append_soup(soup, read_surface(paths[i]));
  soup.name = name.empty() ? std::filesystem::path(paths[0]).stem().string() : name;
  return soup;
}

}  // namespace hulk
