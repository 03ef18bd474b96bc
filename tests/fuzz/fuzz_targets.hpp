// The fuzzed entry points, shared by the libFuzzer targets (fuzz_*.cpp) and by the regression
// test of the normal suite (tests/test_fuzz_regressions.cpp), so a crash input found by a
// fuzzer is replayed through exactly the code that crashed.
#pragma once
#include <sys/mman.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>

#include "hulk/common/error.hpp"
#include "hulk/io/read_mesh.hpp"
#include "hulk/io/read_points.hpp"
#include "hulk/model/solid_spec.hpp"
#include "hulk/surface_io/gocad.hpp"
#include "hulk/surface_io/stl.hpp"
#include "hulk/surface_io/surface_io.hpp"

namespace hulk::fuzz {

// The readers take paths: the input goes to an in-memory file (memfd, a regular file to the
// readers) reused across runs.
inline std::string as_file(const std::uint8_t* data, std::size_t size) {
  static const int fd = ::memfd_create("hulk-fuzz", MFD_CLOEXEC);
  if (fd < 0 || ::ftruncate(fd, 0) != 0) throw std::runtime_error("memfd_create/ftruncate failed");
  std::size_t done = 0;
  while (done < size) {
    const ssize_t w = ::pwrite(fd, data + done, size - done, static_cast<off_t>(done));
    if (w <= 0) throw std::runtime_error("pwrite to memfd failed");
    done += static_cast<std::size_t>(w);
  }
  return "/proc/self/fd/" + std::to_string(fd);
}

// True when the input was read, false when it was refused with the documented error types.
// Anything else (another exception, a sanitizer report) is a finding.
template <class F>
bool accepted(F&& read) {
  try {
    read();
    return true;
  } catch (const InputError&) {
    return false;
  } catch (const ModelError&) {
    return false;
  }
}

inline std::string_view bytes_of(const std::uint8_t* d, std::size_t n) {
  return std::string_view(reinterpret_cast<const char*>(d), n);
}

inline bool run_stl(const std::uint8_t* d, std::size_t n) {
  return accepted([&] { read_stl(as_file(d, n)); });
}
inline bool run_vtu(const std::uint8_t* d, std::size_t n) {
  return accepted([&] { io::read_vtu(as_file(d, n)); });
}
inline bool run_vtk(const std::uint8_t* d, std::size_t n) {
  return accepted([&] { io::read_vtk_legacy(as_file(d, n)); });
}
inline bool run_manifest(const std::uint8_t* d, std::size_t n) {
  return accepted([&] {
    ModelSpec spec = load_manifest(as_file(d, n));
    assign_materials(spec);
  });
}
inline bool run_points(const std::uint8_t* d, std::size_t n) {
  return accepted([&] { io::parse_points(bytes_of(d, n), "points"); });
}

// The other surface readers take the bytes themselves (the name only appears in messages).
inline bool run_surface(SurfaceFormat format, const std::uint8_t* d, std::size_t n) {
  return accepted([&] { read_surface_bytes(bytes_of(d, n), format, "fuzz"); });
}
inline bool run_gocad(const std::uint8_t* d, std::size_t n) {
  return accepted([&] { parse_gocad_model(bytes_of(d, n), "fuzz.ml"); });
}

// Target name -> entry point, for the regression replay.
inline bool run_target(const std::string& target, const std::uint8_t* d, std::size_t n) {
  if (target == "stl") return run_stl(d, n);
  if (target == "vtu") return run_vtu(d, n);
  if (target == "vtk") return run_vtk(d, n);
  if (target == "manifest") return run_manifest(d, n);
  if (target == "points") return run_points(d, n);
  if (target == "off") return run_surface(SurfaceFormat::Off, d, n);
  if (target == "obj") return run_surface(SurfaceFormat::Obj, d, n);
  if (target == "ply") return run_surface(SurfaceFormat::Ply, d, n);
  if (target == "tsurf") return run_surface(SurfaceFormat::GocadTSurf, d, n);
  if (target == "gocad") return run_gocad(d, n);
  throw std::invalid_argument("unknown fuzz target '" + target + "'");
}

}  // namespace hulk::fuzz
