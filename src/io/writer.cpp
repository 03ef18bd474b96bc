// Writer dispatch by extension and the atomic temporary-file-plus-rename output.
#include "hulk/io/writer.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include "hulk/common/error.hpp"
#include "hulk/io/dealii.hpp"
#include "hulk/io/exodus.hpp"
#include "hulk/io/gmsh.hpp"
#include "hulk/io/grdecl.hpp"
#include "hulk/io/mfem.hpp"
#include "hulk/io/pflotran.hpp"
#include "hulk/io/tough.hpp"
#include "hulk/io/vtk.hpp"
#include "hulk/io/vtu.hpp"

namespace hulk::io {

namespace {
std::string lower_extension(const std::string& path) {
  const auto slash = path.find_last_of('/');
  const auto dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string ext = path.substr(dot);
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}
std::string sys_error(const std::string& what, const std::string& path) {
  return what + " '" + path + "': " + std::strerror(errno);
}
constexpr std::size_t kBufferSize = std::size_t(4) << 20;
}  // namespace

Format format_from_path(const std::string& path) {
  const std::string ext = lower_extension(path);
  const auto slash = path.find_last_of('/');
  const std::string base = slash == std::string::npos ? path : path.substr(slash + 1);
  if (ext == ".vtu") return Format::Vtu;
  if (ext == ".vtk") return Format::Vtk;
  if (ext == ".exo" || ext == ".e" || ext == ".ex2") return Format::Exodus;
  if (ext == ".uge") return Format::Pflotran;
  if (ext == ".msh") return Format::Gmsh;
  if (ext == ".mesh" || ext == ".mfem") return Format::Mfem;
  if (ext == ".grdecl") return Format::Grdecl;
  if (ext == ".dealii") return Format::Dealii;
  if (ext == ".tough" || base == "MESH") return Format::Tough;
  throw InputError("output '" + path + "': unknown extension '" + ext +
                   "' (known: .vtu VTK XML, .vtk legacy VTK, .exo/.e Exodus II, .uge PFLOTRAN, "
                   ".msh Gmsh 4.1, .mfem/.mesh MFEM, .grdecl Eclipse, .dealii deal.II hierarchy, MESH or .tough TOUGH; "
                   "or give --format)");
}

Format format_from_name(const std::string& name) {
  std::string n = name;
  for (char& c : n) c = char(std::tolower(static_cast<unsigned char>(c)));
  if (n == "vtu") return Format::Vtu;
  if (n == "vtk") return Format::Vtk;
  if (n == "exodus" || n == "exo" || n == "exodusii") return Format::Exodus;
  if (n == "pflotran" || n == "uge") return Format::Pflotran;
  if (n == "tough" || n == "tough2" || n == "tough3") return Format::Tough;
  if (n == "gmsh" || n == "msh") return Format::Gmsh;
  if (n == "gmsh-binary" || n == "msh-binary") return Format::GmshBinary;
  if (n == "mfem") return Format::Mfem;
  if (n == "grdecl" || n == "eclipse") return Format::Grdecl;
  if (n == "dealii" || n == "deal.ii") return Format::Dealii;
  throw InputError("unknown output format '" + name +
                   "' (known: vtu vtk exodus pflotran tough gmsh gmsh-binary mfem grdecl dealii)");
}

const char* format_name(Format f) {
  switch (f) {
    case Format::Vtu: return "vtu";
    case Format::Vtk: return "vtk";
    case Format::Exodus: return "exodus";
    case Format::Pflotran: return "pflotran";
    case Format::Tough: return "tough";
    case Format::Gmsh: return "gmsh";
    case Format::GmshBinary: return "gmsh-binary";
    case Format::Mfem: return "mfem";
    case Format::Grdecl: return "grdecl";
    case Format::Dealii: return "dealii";
  }
  return "?";
}

Format resolve_format(const std::string& path, const WriteOptions& opts) {
  return opts.format ? *opts.format : format_from_path(path);
}

void write_mesh(const std::string& path, const HexMesh& mesh, const WriteOptions& opts) {
  switch (resolve_format(path, opts)) {
    case Format::Vtu: write_vtu(path, mesh, opts); return;
    case Format::Vtk: write_vtk(path, mesh, opts); return;
    case Format::Exodus: write_exodus(path, mesh, opts); return;
    case Format::Pflotran: write_pflotran(path, mesh, opts); return;
    case Format::Tough: write_tough(path, mesh, opts); return;
    case Format::Gmsh: write_gmsh(path, mesh, opts, false); return;
    case Format::GmshBinary: write_gmsh(path, mesh, opts, true); return;
    case Format::Mfem: write_mfem(path, mesh, opts); return;
    case Format::Grdecl: write_grdecl(path, mesh, opts); return;
    case Format::Dealii: write_dealii(path, mesh, opts); return;
  }
}

bool accepts_conforming(Format f) {
  return f == Format::Vtu || f == Format::Vtk || f == Format::Exodus || f == Format::Gmsh ||
         f == Format::GmshBinary;
}

void write_mesh(const std::string& path, const ConformingMesh& mesh, const WriteOptions& opts) {
  const Format f = resolve_format(path, opts);
  switch (f) {
    case Format::Vtu: write_vtu(path, mesh, opts); return;
    case Format::Vtk: write_vtk(path, mesh, opts); return;
    case Format::Exodus: write_exodus(path, mesh, opts); return;
    case Format::Gmsh: write_gmsh(path, mesh, opts, false); return;
    case Format::GmshBinary: write_gmsh(path, mesh, opts, true); return;
    default:
      throw InputError("output '" + path + "': " + format_name(f) +
                       " does not take a conforming mesh (--conforming writes vtu, vtk, exodus "
                       "and gmsh; " + format_name(f) + " reads the hex mesh with its level jumps "
                       "as it is: write it without --conforming)");
  }
}

AtomicFile::AtomicFile(const std::string& path, std::size_t fail_after_bytes)
    : path_(path), fail_after_(fail_after_bytes) {
  static std::atomic<unsigned> counter{0};
  const auto slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "" : path.substr(0, slash + 1);
  const std::string base = slash == std::string::npos ? path : path.substr(slash + 1);
  if (base.empty()) throw std::runtime_error("output path '" + path + "' names a directory");
  for (int attempt = 0; attempt < 100 && fd_ < 0; ++attempt) {
    temp_ = dir + "." + base + ".tmp." + std::to_string(::getpid()) + "." +
            std::to_string(counter++);
    fd_ = ::open(temp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd_ < 0 && errno != EEXIST) break;
  }
  if (fd_ < 0) throw std::runtime_error(sys_error("cannot create output file next to", path));
  buf_.resize(kBufferSize);
}

AtomicFile::~AtomicFile() {
  if (!committed_) discard();
}

void AtomicFile::discard() noexcept {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  if (!temp_.empty()) ::unlink(temp_.c_str());
}

void AtomicFile::raw_write(const char* p, std::size_t n) {
  while (n > 0) {
    ssize_t w = ::write(fd_, p, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error(sys_error("write failed for", path_));
    }
    p += w;
    n -= std::size_t(w);
  }
}

void AtomicFile::flush() {
  if (used_) raw_write(buf_.data(), used_);
  used_ = 0;
}

void AtomicFile::write(const void* data, std::size_t n) {
  if (fd_ < 0 || committed_) throw std::logic_error("AtomicFile: write after commit");
  if (fail_after_ && total_ + n > fail_after_) {
    // Testing aid: get the partial data onto disk first, then fail like a full disk would.
    const std::size_t part = fail_after_ - total_;
    write(data, part);
    flush();
    throw std::runtime_error("write failed for '" + path_ + "': simulated I/O error");
  }
  total_ += n;
  const char* p = static_cast<const char*>(data);
  if (used_ + n <= buf_.size()) {
    std::memcpy(buf_.data() + used_, p, n);
    used_ += n;
    return;
  }
  flush();
  if (n >= buf_.size()) {
    raw_write(p, n);
  } else {
    std::memcpy(buf_.data(), p, n);
    used_ = n;
  }
}

void AtomicFile::commit() {
  if (committed_) return;
  flush();
  if (::close(fd_) != 0) {
    fd_ = -1;
    throw std::runtime_error(sys_error("closing failed for", path_));
  }
  fd_ = -1;
  if (::rename(temp_.c_str(), path_.c_str()) != 0)
    throw std::runtime_error(sys_error("cannot rename temporary file to", path_));
  committed_ = true;
}

}  // namespace hulk::io
