// Output checks before meshing (see output_check.hpp).
#include "hulk/io/output_check.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <set>

#include "hulk/common/atomic_file.hpp"
#include "hulk/common/error.hpp"
#include "hulk/io/pflotran.hpp"
#include "mesh_common.hpp"

namespace hulk::io {

namespace {

std::string folder_of(const std::string& path) {
  const auto slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? "/" : path.substr(0, slash);
}

const char* file_kind(mode_t m) {
  if (S_ISDIR(m)) return "a directory";
  if (S_ISFIFO(m)) return "a FIFO";
  if (S_ISCHR(m) || S_ISBLK(m)) return "a device";
  if (S_ISSOCK(m)) return "a socket";
  return "not a regular file";
}

// The folder exists and a new file can be created in it (a real probe: permissions, read-only
// mounts and ACLs all answer the same way the writer's temporary file will meet them).
void check_folder(const std::string& output, const std::string& file) {
  const std::string dir = folder_of(file);
  struct stat st;
  if (::stat(dir.c_str(), &st) != 0)
    throw InputError("output '" + output + "': folder '" + dir + "' " +
                     (errno == ENOENT ? "does not exist" : std::strerror(errno)));
  if (!S_ISDIR(st.st_mode)) throw InputError("output '" + output + "': '" + dir + "' is not a folder");
  try {
    AtomicFile probe(file);  // the writer's own temporary, removed again on destruction
  } catch (const OutputError& e) {
    throw InputError("output '" + output + "': cannot create files in folder '" + dir + "': " + e.what());
  }
}

void check_target(const std::string& output, const std::string& file) {
  if (file.empty() || file.back() == '/')
    throw InputError("output '" + output + "': names a folder, not a file");
  struct stat st;
  if (::stat(file.c_str(), &st) == 0 && !S_ISREG(st.st_mode))
    throw InputError("output '" + output + "': '" + file + "' is " + file_kind(st.st_mode) +
                     "; give a regular file or a new name");
}

}  // namespace

void check_output_file(const std::string& path) {
  check_target(path, path);
  check_folder(path, path);
}

std::vector<std::string> output_files(const std::string& path, const WriteOptions& opts) {
  if (resolve_format(path, opts) == Format::Pflotran) return {path, pflotran_material_path(path)};
  return {path};
}

void check_output(const std::string& path, const WriteOptions& opts, const MeshKind& kind) {
  const Format f = resolve_format(path, opts);  // unknown extension or name: InputError
  const std::string what = std::string("output '") + path + "' (" + format_name(f) + ")";
  if (f == Format::Grdecl && !(kind.structured && kind.all_leaves))
    throw ModelError(what + ": GRDECL holds only a plain structured grid: every cell at one level and "
                     "none dropped (--cycles 0, no --drop-background)");
  if (f == Format::Dealii && !kind.all_leaves)
    throw ModelError(what + ": the deal.II hierarchy needs every leaf (deal.II cannot remove refined "
                     "cells): leave out --drop-background and drop cells by material id in the program");
  if (f == Format::Mfem && kind.balance != Balance::Vertex && !kind.structured)
    throw ModelError(what + ": MFEM's vertex_parents need 2:1 balance at vertices (--balance vertex)");
  for (const std::string& file : output_files(path, opts)) {
    check_target(path, file);
    check_folder(path, file);
  }
}

void check_outputs(const std::vector<std::string>& paths, const WriteOptions& opts, const MeshKind& kind) {
  std::set<std::string> seen;
  for (const std::string& p : paths) {
    check_output(p, opts, kind);
    for (const std::string& file : output_files(p, opts))
      if (!seen.insert(file).second)
        throw InputError("output '" + p + "': '" + file + "' would be written twice in this run");
  }
}

}  // namespace hulk::io
