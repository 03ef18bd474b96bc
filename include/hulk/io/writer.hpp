// Mesh output: format chosen by file extension, every file written atomically (temporary file in
// the same directory, renamed into place on success), so a failed run leaves no partial mesh.
#pragma once
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace hulk {
class HexMesh;
class ConformingMesh;
}

namespace hulk::io {

enum class Format { Vtu, Vtk, Exodus, Pflotran, Tough, Gmsh, GmshBinary, Mfem, Grdecl, Dealii };

struct WriteOptions {
  bool compress = false;          // VTU: zlib blocks (vtkZLibDataCompressor)
  int compression_level = 6;      // zlib level 1..9
  int threads = 1;                // compression threads; output does not depend on it
  std::string title = "hulk-robust mesh";  // legacy VTK title line, QA records
  std::size_t fail_after_bytes = 0;  // testing aid: simulate an I/O error after this many bytes
  std::optional<Format> format;   // overrides the extension (--format NAME)
  std::string command_line;       // Exodus QA/info records and file headers (provenance)
  bool material_sidesets = true;  // Exodus: one side set per pair of touching materials
  std::string grdecl_keyword = "SATNUM";  // GRDECL: integer keyword holding the material id
  bool vtk_ascii_3 = false;       // legacy VTK: ASCII version 3.0 (deal.II's GridIn::read_vtk)
};

// Format from the extension (case-insensitive): .vtu .vtk .exo/.e/.ex2 .uge .msh .mfem/.mesh
// .grdecl .dealii;
// a file named MESH (no extension, TOUGH's convention) or *.tough is TOUGH. Throws InputError
// naming the known ones.
Format format_from_path(const std::string& path);
// Format from a --format name: vtu vtk exodus pflotran tough gmsh gmsh-binary mfem grdecl dealii
// (plus aliases exo, msh, msh-binary, uge, eclipse). Throws InputError naming the known ones.
Format format_from_name(const std::string& name);
const char* format_name(Format f);
// The format write_mesh uses for `path` under `opts` (override first, then the extension).
Format resolve_format(const std::string& path, const WriteOptions& opts);

// Write `mesh` to `path` in opts.format or else the format its extension names. Formats that
// write a second file (PFLOTRAN's material file) name it after `path` (see pflotran.hpp).
void write_mesh(const std::string& path, const HexMesh& mesh, const WriteOptions& opts = {});
// The conforming mixed mesh (--conforming): VTU, VTK, Exodus and Gmsh. The finite-volume and
// structured formats (PFLOTRAN, TOUGH, GRDECL) and MFEM throw InputError: they take the hex mesh.
void write_mesh(const std::string& path, const ConformingMesh& mesh, const WriteOptions& opts = {});
// True when `f` can hold a conforming mixed mesh.
bool accepts_conforming(Format f);

// A file that appears at `path` only on commit(): data goes to a unique temporary file in the
// same directory (same file system, so the rename is atomic). Destruction without commit()
// removes the temporary. Writes are buffered in large blocks. Errors throw std::runtime_error.
class AtomicFile {
 public:
  explicit AtomicFile(const std::string& path, std::size_t fail_after_bytes = 0);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  void write(const void* data, std::size_t n);
  void write(std::string_view s) { write(s.data(), s.size()); }
  std::size_t bytes_written() const { return total_; }
  void commit();
  const std::string& temp_path() const { return temp_; }

 private:
  void flush();
  void raw_write(const char* p, std::size_t n);
  void discard() noexcept;

  std::string path_, temp_;
  int fd_ = -1;
  bool committed_ = false;
  std::size_t total_ = 0, fail_after_ = 0;
  std::vector<char> buf_;
  std::size_t used_ = 0;
};

}  // namespace hulk::io
