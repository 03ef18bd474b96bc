// Mesh readers: dispatch, file loading, value conversion and hexahedron assembly shared by the
// VTU and legacy VTK parsers.
#include "hulk/io/read_mesh.hpp"

#include <algorithm>
#include <bit>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>

#include "hulk/common/error.hpp"
#include "hulk/common/read_file.hpp"
#include "hulk/hexmesh/hexmesh.hpp"
#include "read_mesh_common.hpp"

namespace hulk::io {

namespace detail {

std::string load_file(const std::string& path) { return read_regular_file(path, "mesh file"); }

bool vtype_from_vtu(std::string_view n, VType& t) {
  static const std::pair<const char*, VType> names[] = {
      {"Int8", VType::Int8},     {"UInt8", VType::UInt8},     {"Int16", VType::Int16},
      {"UInt16", VType::UInt16}, {"Int32", VType::Int32},     {"UInt32", VType::UInt32},
      {"Int64", VType::Int64},   {"UInt64", VType::UInt64},   {"Float32", VType::Float32},
      {"Float64", VType::Float64}, {"Char", VType::Int8},     {"UChar", VType::UInt8}};
  for (auto& [s, v] : names)
    if (n == s) return t = v, true;
  return false;
}

bool vtype_from_legacy(std::string_view n, VType& t) {
  // "long" is 8 bytes where VTK's legacy files come from (LP64); vtkIdType is vtktypeint64.
  static const std::pair<const char*, VType> names[] = {
      {"char", VType::Int8},           {"unsigned_char", VType::UInt8},
      {"short", VType::Int16},         {"unsigned_short", VType::UInt16},
      {"int", VType::Int32},           {"unsigned_int", VType::UInt32},
      {"long", VType::Int64},          {"unsigned_long", VType::UInt64},
      {"vtktypeint64", VType::Int64},  {"vtktypeuint64", VType::UInt64},
      {"vtkIdType", VType::Int64},     {"float", VType::Float32},
      {"double", VType::Float64},      {"vtktypeint32", VType::Int32},
      {"vtktypeuint32", VType::UInt32}};
  for (auto& [s, v] : names)
    if (n == s) return t = v, true;
  return false;
}

std::size_t vtype_size(VType t) {
  switch (t) {
    case VType::Int8: case VType::UInt8: return 1;
    case VType::Int16: case VType::UInt16: return 2;
    case VType::Int32: case VType::UInt32: case VType::Float32: return 4;
    default: return 8;
  }
}

bool vtype_is_float(VType t) { return t == VType::Float32 || t == VType::Float64; }

namespace {

template <class S>
S load(const char* p, bool swap) {
  using U = std::conditional_t<sizeof(S) == 1, std::uint8_t,
            std::conditional_t<sizeof(S) == 2, std::uint16_t,
            std::conditional_t<sizeof(S) == 4, std::uint32_t, std::uint64_t>>>;
  U u;
  std::memcpy(&u, p, sizeof u);
  if (swap) {
    if constexpr (sizeof(U) == 2) u = __builtin_bswap16(u);
    else if constexpr (sizeof(U) == 4) u = __builtin_bswap32(u);
    else if constexpr (sizeof(U) == 8) u = __builtin_bswap64(u);
  }
  return std::bit_cast<S>(u);
}

template <class S, class T, class F>
void convert_as(const char* data, std::size_t n, bool swap, std::vector<T>& out, F&& cast) {
  const std::size_t base = out.size();
  out.resize(base + n);
  T* o = out.data() + base;
  if (!swap && std::is_same_v<S, T>) {
    if (n) std::memcpy(o, data, n * sizeof(S));
    return;
  }
  for (std::size_t i = 0; i < n; ++i) o[i] = cast(load<S>(data + i * sizeof(S), swap));
}

template <class T, class F>
void dispatch(const char* d, std::size_t n, VType t, bool swap, std::vector<T>& out, F&& cast) {
  switch (t) {
    case VType::Int8: return convert_as<std::int8_t>(d, n, swap, out, cast);
    case VType::UInt8: return convert_as<std::uint8_t>(d, n, swap, out, cast);
    case VType::Int16: return convert_as<std::int16_t>(d, n, swap, out, cast);
    case VType::UInt16: return convert_as<std::uint16_t>(d, n, swap, out, cast);
    case VType::Int32: return convert_as<std::int32_t>(d, n, swap, out, cast);
    case VType::UInt32: return convert_as<std::uint32_t>(d, n, swap, out, cast);
    case VType::Int64: return convert_as<std::int64_t>(d, n, swap, out, cast);
    case VType::UInt64: return convert_as<std::uint64_t>(d, n, swap, out, cast);
    case VType::Float32: return convert_as<float>(d, n, swap, out, cast);
    case VType::Float64: return convert_as<double>(d, n, swap, out, cast);
  }
}

std::int64_t to_int(double v, const std::string& what) {
  if (!(std::abs(v) < 9.2e18) || v != std::floor(v))
    throw InputError(what + ": value " + std::to_string(v) + " is not an integer");
  return static_cast<std::int64_t>(v);
}

}  // namespace

void convert(const char* data, std::size_t n, VType t, bool swap, std::vector<double>& out) {
  dispatch(data, n, t, swap, out, [](auto v) { return static_cast<double>(v); });
}

void convert(const char* data, std::size_t n, VType t, bool swap, std::vector<std::int64_t>& out,
             const std::string& what) {
  dispatch(data, n, t, swap, out, [&](auto v) -> std::int64_t {
    if constexpr (std::is_floating_point_v<decltype(v)>) return to_int(v, what);
    else if constexpr (std::is_same_v<decltype(v), std::uint64_t>) {
      if (v > std::uint64_t(INT64_MAX)) throw InputError(what + ": value out of range");
      return static_cast<std::int64_t>(v);
    } else {
      return static_cast<std::int64_t>(v);
    }
  });
}

void parse_ascii(std::string_view text, std::size_t& pos, std::size_t n, bool integer,
                 std::vector<double>* reals, std::vector<std::int64_t>* ints, const std::string& what) {
  const char* p = text.data() + pos;
  const char* end = text.data() + text.size();
  std::size_t got = 0;
  while (got < n) {
    while (p < end && std::isspace(static_cast<unsigned char>(*p))) ++p;
    if (p == end) {
      if (n == kAll) break;
      throw InputError(what + ": expected " + std::to_string(n) + " values, found " + std::to_string(got));
    }
    if (integer && ints) {
      std::int64_t v = 0;
      auto r = std::from_chars(p, end, v);
      if (r.ec == std::errc() && (r.ptr == end || std::isspace(static_cast<unsigned char>(*r.ptr)))) {
        ints->push_back(v);
        p = r.ptr;
        ++got;
        continue;
      }
    }
    double v = 0;
    auto r = std::from_chars(p, end, v);
    if (r.ec != std::errc() || (r.ptr != end && !std::isspace(static_cast<unsigned char>(*r.ptr)))) {
      const char* e = p;
      while (e < end && !std::isspace(static_cast<unsigned char>(*e)) && e - p < 20) ++e;
      throw InputError(what + ": bad number '" + std::string(p, e) + "'");
    }
    if (reals) reals->push_back(v);
    if (ints) ints->push_back(to_int(v, what));
    p = r.ptr;
    ++got;
  }
  pos = static_cast<std::size_t>(p - text.data());
}

void assemble(CellLists& L, const ReadMeshOptions& opts, ReadMesh& out) {
  const std::string& path = out.path;
  const std::size_t nc = L.types.size();
  if (L.offsets.size() != nc)
    throw InputError(path + ": " + std::to_string(L.offsets.size()) + " cell offsets for " +
                     std::to_string(nc) + " cell types");
  const std::uint64_t np = L.points.size();
  out.points = std::move(L.points);
  out.float32_points = L.float32_points;
  out.cell_arrays = L.cell_arrays;

  // Voxel corners are in x-fastest lattice order; hexahedra go around the bottom then the top.
  static constexpr int kVoxelToHex[8] = {0, 1, 3, 2, 4, 5, 7, 6};
  std::vector<std::uint8_t> is_hex(nc, 0);
  std::size_t nhex = 0;
  std::int64_t prev = 0;
  for (std::size_t c = 0; c < nc; ++c) {
    const std::int64_t end = L.offsets[c];
    if (end < prev || end > static_cast<std::int64_t>(L.conn.size()))
      throw InputError(path + ": cell " + std::to_string(c) + " has a bad connectivity offset");
    const std::int64_t t = L.types[c];
    if (t == 11 || t == 12) {
      if (end - prev != 8)
        throw InputError(path + ": cell " + std::to_string(c) + " (VTK type " + std::to_string(t) +
                         ") has " + std::to_string(end - prev) + " corners, expected 8");
      is_hex[c] = 1;
      ++nhex;
    } else {
      ++out.skipped[static_cast<int>(t)];
    }
    prev = end;
  }
  out.hex.resize(8 * nhex);
  std::size_t h = 0;
  prev = 0;
  for (std::size_t c = 0; c < nc; ++c) {
    const std::int64_t end = L.offsets[c];
    if (is_hex[c]) {
      const std::int64_t* v = L.conn.data() + prev;
      const bool voxel = L.types[c] == 11;
      for (int k = 0; k < 8; ++k) {
        const std::int64_t id = v[voxel ? kVoxelToHex[k] : k];
        if (id < 0 || static_cast<std::uint64_t>(id) >= np)
          throw InputError(path + ": cell " + std::to_string(c) + " refers to point " +
                           std::to_string(id) + " of " + std::to_string(np));
        out.hex[8 * h + k] = static_cast<std::uint64_t>(id);
      }
      ++h;
    }
    prev = end;
  }
  L.conn.clear();
  L.conn.shrink_to_fit();

  std::string name = opts.material_array;
  auto has = [&](const std::string& n) {
    return std::find(L.cell_arrays.begin(), L.cell_arrays.end(), n) != L.cell_arrays.end();
  };
  if (!name.empty() && !has(name)) {
    std::string list;
    for (auto& a : L.cell_arrays) list += (list.empty() ? "" : ", ") + a;
    throw InputError(path + ": no cell array '" + name + "' (cell arrays: " +
                     (list.empty() ? "none" : list) + ")");
  }
  if (name.empty())
    for (const char* f : kMaterialFallbacks)
      if (has(f)) {
        name = f;
        break;
      }
  out.material.assign(nhex, 0);
  if (name.empty()) return;
  out.material_array = name;
  std::vector<std::int64_t> all = L.decode_cell_array(name);
  if (all.size() != nc)
    throw InputError(path + ": cell array '" + name + "' has " + std::to_string(all.size()) +
                     " values for " + std::to_string(nc) + " cells");
  h = 0;
  for (std::size_t c = 0; c < nc; ++c) {
    if (!is_hex[c]) continue;
    if (all[c] < INT32_MIN || all[c] > INT32_MAX)
      throw InputError(path + ": material " + std::to_string(all[c]) + " out of the 32-bit range");
    out.material[h++] = static_cast<std::int32_t>(all[c]);
  }
}

}  // namespace detail

ReadMesh read_mesh_view(const HexMesh& mesh, const std::string& path) {
  ReadMesh out;
  out.path = path;
  out.format = "memory";
  out.points = mesh.nodes();
  out.hex.assign(mesh.connectivity().begin(), mesh.connectivity().end());
  out.material = mesh.material();
  out.material_array = "MaterialIDs";
  out.cell_arrays = {"MaterialIDs", "level"};
  for (const Material& m : mesh.materials()) out.material_names.emplace(m.id, m.name);
  return out;
}

ReadMesh read_mesh(const std::string& path, const ReadMeshOptions& opts) {
  std::string ext;
  if (auto dot = path.rfind('.'); dot != std::string::npos && path.find('/', dot) == std::string::npos)
    for (char c : path.substr(dot + 1)) ext += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext == "vtu") return read_vtu(path, opts);
  if (ext == "vtk") return read_vtk_legacy(path, opts);
  // Unknown extension: sniff the first bytes.
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open file");
  char head[64] = {};
  in.read(head, sizeof head - 1);
  std::string_view s(head, static_cast<std::size_t>(in.gcount()));
  if (s.starts_with("# vtk DataFile")) return read_vtk_legacy(path, opts);
  if (s.find("<?xml") != std::string_view::npos || s.find("<VTKFile") != std::string_view::npos)
    return read_vtu(path, opts);
  throw InputError(path + ": unknown mesh format (readable: .vtu, legacy .vtk)");
}

}  // namespace hulk::io
