// VTU writer: XML header with appended raw binary arrays (UInt64 headers), optional zlib blocks
// compressed in parallel; arrays stream from the HexMesh where the layout already matches.
#include "hulk/io/vtu.hpp"

#include <zlib.h>

#include <algorithm>
#include <bit>
#include <cstring>
#include <stdexcept>
#include <thread>

#include "hulk/hexmesh/conforming.hpp"
#include "hulk/hexmesh/hexmesh.hpp"

namespace hulk::io {

static_assert(std::endian::native == std::endian::little, "the VTU writer assumes little endian");

namespace {

struct Array {
  std::string name, type;
  int components = 1;
  const void* data = nullptr;
  std::size_t bytes = 0;
  std::vector<char> owned;      // converted data when the mesh layout does not match
  std::vector<char> packed;     // compressed form: header + blocks
  std::size_t stored = 0;       // bytes in the appended section
};

template <class T>
void own(Array& a, const std::vector<T>& v) {
  a.owned.resize(v.size() * sizeof(T));
  if (!v.empty()) std::memcpy(a.owned.data(), v.data(), a.owned.size());
  a.data = a.owned.data();
  a.bytes = a.owned.size();
}

std::string xml_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default:
        // Control characters are not allowed in XML 1.0 attributes.
        if (static_cast<unsigned char>(c) < 0x20) out += '_';
        else out += c;
    }
  }
  return out;
}

constexpr std::size_t kBlock = std::size_t(1) << 20;

// vtkZLibDataCompressor layout: [nblocks, block size, last partial size, csize...] + blocks.
void compress(Array& a, int level, int threads) {
  const std::size_t nb = (a.bytes + kBlock - 1) / kBlock;
  std::vector<std::vector<char>> blocks(nb);
  auto work = [&](std::size_t b0, std::size_t b1) {
    for (std::size_t b = b0; b < b1; ++b) {
      const std::size_t off = b * kBlock, len = std::min(kBlock, a.bytes - off);
      uLongf cap = compressBound(uLong(len));
      blocks[b].resize(cap);
      if (compress2(reinterpret_cast<Bytef*>(blocks[b].data()), &cap,
                    static_cast<const Bytef*>(a.data) + off, uLong(len), level) != Z_OK)
        throw std::runtime_error("zlib compression failed");
      blocks[b].resize(cap);
    }
  };
  const std::size_t t = std::max<std::size_t>(1, std::min<std::size_t>(threads, nb));
  if (t == 1) {
    work(0, nb);
  } else {
    std::vector<std::thread> pool;
    std::vector<std::exception_ptr> err(t);
    for (std::size_t w = 0; w < t; ++w)
      pool.emplace_back([&, w] {
        try {
          work(nb * w / t, nb * (w + 1) / t);
        } catch (...) {
          err[w] = std::current_exception();
        }
      });
    for (auto& th : pool) th.join();
    for (auto& e : err)
      if (e) std::rethrow_exception(e);
  }
  std::vector<std::uint64_t> header{nb, kBlock, a.bytes % kBlock};
  std::size_t total = 0;
  for (auto& b : blocks) {
    header.push_back(b.size());
    total += b.size();
  }
  a.packed.resize(header.size() * 8 + total);
  std::memcpy(a.packed.data(), header.data(), header.size() * 8);
  std::size_t pos = header.size() * 8;
  for (auto& b : blocks) {
    std::memcpy(a.packed.data() + pos, b.data(), b.size());
    pos += b.size();
  }
  a.stored = a.packed.size();
  a.owned.clear();
  a.owned.shrink_to_fit();
}

// Points, connectivity (Int32 unless the mesh needs Int64), offsets, types, MaterialIDs, level.
template <class Mesh, class Offset, class Type>
std::vector<Array> mesh_arrays(const Mesh& mesh, Offset end_of, Type type_of) {
  const std::size_t np = mesh.num_nodes(), nc = mesh.num_cells();
  const bool wide = np > 0x7fffffffu || mesh.connectivity().size() > 0x7fffffffu;
  std::vector<Array> arrays(6);
  Array& pts = arrays[0];
  pts.name = "Points", pts.type = "Float64", pts.components = 3;
  static_assert(sizeof(Vec3) == 3 * sizeof(double));
  pts.data = mesh.nodes().data(), pts.bytes = np * sizeof(Vec3);

  Array& conn = arrays[1];
  conn.name = "connectivity", conn.type = wide ? "Int64" : "Int32";
  if (wide) {
    own(conn, std::vector<std::int64_t>(mesh.connectivity().begin(), mesh.connectivity().end()));
  } else {
    conn.data = mesh.connectivity().data(), conn.bytes = mesh.connectivity().size() * 4;
  }
  Array& offs = arrays[2];
  offs.name = "offsets", offs.type = wide ? "Int64" : "Int32";
  if (wide) {
    std::vector<std::int64_t> o(nc);
    for (std::size_t c = 0; c < nc; ++c) o[c] = std::int64_t(end_of(c));
    own(offs, o);
  } else {
    std::vector<std::int32_t> o(nc);
    for (std::size_t c = 0; c < nc; ++c) o[c] = std::int32_t(end_of(c));
    own(offs, o);
  }
  Array& types = arrays[3];
  types.name = "types", types.type = "UInt8";
  std::vector<std::uint8_t> t(nc);
  for (std::size_t c = 0; c < nc; ++c) t[c] = type_of(c);
  own(types, t);
  Array& mat = arrays[4];
  mat.name = "MaterialIDs", mat.type = "Int32";
  mat.data = mesh.material().data(), mat.bytes = nc * 4;
  Array& lev = arrays[5];
  lev.name = "level", lev.type = "Int32";
  own(lev, std::vector<std::int32_t>(mesh.level().begin(), mesh.level().end()));
  return arrays;
}

void write_arrays(const std::string& path, std::size_t np, std::size_t nc,
                  const std::vector<Material>& materials, std::vector<Array>& arrays,
                  const WriteOptions& opts) {
  std::size_t offset = 0;
  std::vector<std::size_t> offsets;
  for (Array& a : arrays) {
    if (opts.compress) compress(a, std::clamp(opts.compression_level, 1, 9), opts.threads);
    else a.stored = 8 + a.bytes;
    offsets.push_back(offset);
    offset += a.stored;
  }

  std::string x;
  x += "<?xml version=\"1.0\"?>\n";
  x += "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" "
       "header_type=\"UInt64\"";
  if (opts.compress) x += " compressor=\"vtkZLibDataCompressor\"";
  x += ">\n  <UnstructuredGrid>\n";
  if (!materials.empty()) {
    x += "    <FieldData>\n";
    for (const Material& m : materials)
      x += "      <DataArray type=\"Int32\" Name=\"" + xml_escape(m.name) +
           "\" NumberOfTuples=\"1\" format=\"ascii\">" + std::to_string(m.id) + "</DataArray>\n";
    x += "    </FieldData>\n";
  }
  x += "    <Piece NumberOfPoints=\"" + std::to_string(np) + "\" NumberOfCells=\"" +
       std::to_string(nc) + "\">\n";
  auto da = [&](std::size_t i) {
    const Array& a = arrays[i];
    std::string s = "        <DataArray type=\"" + a.type + "\" Name=\"" + a.name + "\"";
    if (a.components != 1) s += " NumberOfComponents=\"" + std::to_string(a.components) + "\"";
    s += " format=\"appended\" offset=\"" + std::to_string(offsets[i]) + "\"/>\n";
    return s;
  };
  x += "      <Points>\n" + da(0) + "      </Points>\n";
  x += "      <Cells>\n" + da(1) + da(2) + da(3) + "      </Cells>\n";
  x += "      <CellData Scalars=\"MaterialIDs\">\n" + da(4) + da(5) + "      </CellData>\n";
  x += "    </Piece>\n  </UnstructuredGrid>\n  <AppendedData encoding=\"raw\">\n   _";

  AtomicFile out(path, opts.fail_after_bytes);
  out.write(x);
  for (const Array& a : arrays) {
    if (opts.compress) {
      out.write(a.packed.data(), a.packed.size());
    } else {
      const std::uint64_t n = a.bytes;
      out.write(&n, 8);
      out.write(a.data, a.bytes);
    }
  }
  out.write("\n  </AppendedData>\n</VTKFile>\n");
  out.commit();
}


}  // namespace

void write_vtu(const std::string& path, const HexMesh& mesh, const WriteOptions& opts) {
  auto arrays = mesh_arrays(mesh, [](std::size_t c) { return 8 * (c + 1); },
                            [](std::size_t) { return std::uint8_t(12); });  // VTK_HEXAHEDRON
  write_arrays(path, mesh.num_nodes(), mesh.num_cells(), mesh.materials(), arrays, opts);
}

void write_vtu(const std::string& path, const ConformingMesh& mesh, const WriteOptions& opts) {
  auto arrays = mesh_arrays(mesh, [&](std::size_t c) { return mesh.offsets()[c + 1]; },
                            [&](std::size_t c) { return std::uint8_t(kVtkCellType[int(mesh.type(c))]); });
  write_arrays(path, mesh.num_nodes(), mesh.num_cells(), mesh.materials(), arrays, opts);
}

}  // namespace hulk::io
