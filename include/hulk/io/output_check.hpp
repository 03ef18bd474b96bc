// Checks an output before any meshing work is done: the format is known and accepts the kind of
// mesh the run will make, the folder exists and takes new files, and the target is a regular
// file or absent (never a directory, FIFO, device or socket). A run with a bad -o then stops in
// milliseconds instead of after all cycles.
#pragma once
#include <string>
#include <vector>

#include "hulk/forest/forest.hpp"
#include "hulk/io/writer.hpp"

namespace hulk::io {

// What the mesher will produce, known from the options alone.
struct MeshKind {
  bool structured = false;   // every leaf at one level (no refinement cycles)
  bool all_leaves = true;    // no cell dropped (no --drop-background)
  Balance balance = Balance::Vertex;
};

// Throws InputError (unknown format, bad path, folder missing or not writable, target not a
// regular file) or ModelError (the format cannot hold this kind of mesh), naming the output.
// Also checks the extra files a format writes next to `path` (PFLOTRAN's material file).
void check_output(const std::string& path, const WriteOptions& opts, const MeshKind& kind);
// Every path of a run: each one checked, and no file written twice in one run.
void check_outputs(const std::vector<std::string>& paths, const WriteOptions& opts, const MeshKind& kind);

// The folder and target checks alone, for other files a run writes (reports, digests).
void check_output_file(const std::string& path);

// The files write_mesh(path) creates: `path` and the extra files of its format.
std::vector<std::string> output_files(const std::string& path, const WriteOptions& opts);

}  // namespace hulk::io
