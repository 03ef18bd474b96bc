// Distributed VTU output: one piece per rank (its leaves, nodes shared within the piece, raw
// appended binary) and a .pvtu index naming the pieces, as ParaView reads in parallel.
#include <filesystem>
#include <string>
#include <unordered_map>

#include "hulk/common/atomic_file.hpp"
#include "hulk/common/error.hpp"
#include "p4est_internal.hpp"

namespace hulk::p4est {

namespace {

struct Appended {
  std::string xml, data;
  // Adds an array of n values of type T (raw little-endian, preceded by its UInt64 byte count).
  template <class T>
  void add(const std::string& element, const std::vector<T>& v) {
    xml += element + " format=\"appended\" offset=\"" + std::to_string(data.size()) + "\"/>\n";
    const std::uint64_t bytes = v.size() * sizeof(T);
    data.append(reinterpret_cast<const char*>(&bytes), sizeof bytes);
    data.append(reinterpret_cast<const char*>(v.data()), bytes);
  }
};

const char* kCellArrays[] = {"MaterialIDs", "level", "rank"};  // the serial VTU writer's names

std::string piece_name(const std::string& stem, int rank) { return stem + "_" + std::to_string(rank) + ".vtu"; }

}  // namespace

void write_pvtu(MPI_Comm comm, const std::string& pvtu_path, const Forest& g, const std::vector<LeafRecord>& all,
                std::optional<std::int32_t> drop_material) {
  std::vector<LeafRecord> local;
  for (const LeafRecord& r : all)
    if (!drop_material || r.material != *drop_material) local.push_back(r);
  int rank = 0, size = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &size);
  const std::filesystem::path path(pvtu_path);
  if (path.extension() != ".pvtu") throw InputError("--pvtu '" + pvtu_path + "': the index must end in .pvtu");
  const std::string stem = path.stem().string();
  const std::filesystem::path dir = path.parent_path();

  // Nodes: lattice points of the leaves' corners, numbered in first use.
  struct Key {
    std::uint32_t x, y, z;
    bool operator==(const Key&) const = default;
  };
  struct KeyHash {
    std::size_t operator()(const Key& k) const {
      return (std::size_t(k.x) * 0x9E3779B97F4A7C15ull) ^ (std::size_t(k.y) * 0xC2B2AE3D27D4EB4Full) ^ k.z;
    }
  };
  std::unordered_map<Key, std::int64_t, KeyHash> node;
  std::vector<double> points;
  std::vector<std::int64_t> conn, offsets;
  std::vector<std::uint8_t> types(local.size(), 12);  // VTK_HEXAHEDRON
  std::vector<std::int32_t> material, level, owner(local.size(), rank);
  static const int corner[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  for (const LeafRecord& r : local) {
    const std::uint32_t s = g.edge(static_cast<int>(r.level));
    for (const auto& c : corner) {
      Key k{r.x + (c[0] ? s : 0), r.y + (c[1] ? s : 0), r.z + (c[2] ? s : 0)};
      auto [it, added] = node.try_emplace(k, static_cast<std::int64_t>(node.size()));
      if (added) {
        const Vec3 p = g.lattice_point(k.x, k.y, k.z);
        points.insert(points.end(), {p.x, p.y, p.z});
      }
      conn.push_back(it->second);
    }
    offsets.push_back(static_cast<std::int64_t>(conn.size()));
    material.push_back(r.material);
    level.push_back(static_cast<std::int32_t>(r.level));
  }
  Appended a;
  a.xml = "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" "
          "header_type=\"UInt64\">\n<UnstructuredGrid>\n<Piece NumberOfPoints=\"" +
          std::to_string(node.size()) + "\" NumberOfCells=\"" + std::to_string(local.size()) + "\">\n<Points>\n";
  a.add("<DataArray type=\"Float64\" NumberOfComponents=\"3\"", points);
  a.xml += "</Points>\n<Cells>\n";
  a.add("<DataArray type=\"Int64\" Name=\"connectivity\"", conn);
  a.add("<DataArray type=\"Int64\" Name=\"offsets\"", offsets);
  a.add("<DataArray type=\"UInt8\" Name=\"types\"", types);
  a.xml += "</Cells>\n<CellData Scalars=\"MaterialIDs\">\n";
  a.add("<DataArray type=\"Int32\" Name=\"MaterialIDs\"", material);
  a.add("<DataArray type=\"Int32\" Name=\"level\"", level);
  a.add("<DataArray type=\"Int32\" Name=\"rank\"", owner);
  a.xml += "</CellData>\n</Piece>\n</UnstructuredGrid>\n<AppendedData encoding=\"raw\">\n_";
  write_file_atomically((dir / piece_name(stem, rank)).string(), a.xml + a.data + "\n</AppendedData>\n</VTKFile>\n");

  // The index only once every piece exists.
  int ok = 1, all_ok = 0;
  MPI_Allreduce(&ok, &all_ok, 1, MPI_INT, MPI_MIN, comm);
  if (rank != 0) return;
  std::string x = "<?xml version=\"1.0\"?>\n<VTKFile type=\"PUnstructuredGrid\" version=\"1.0\" "
                  "byte_order=\"LittleEndian\" header_type=\"UInt64\">\n<PUnstructuredGrid GhostLevel=\"0\">\n"
                  "<PPoints>\n<PDataArray type=\"Float64\" NumberOfComponents=\"3\"/>\n</PPoints>\n"
                  "<PCellData Scalars=\"MaterialIDs\">\n";
  for (const char* name : kCellArrays) x += std::string("<PDataArray type=\"Int32\" Name=\"") + name + "\"/>\n";
  x += "</PCellData>\n";
  for (int r = 0; r < size; ++r) x += "<Piece Source=\"" + piece_name(stem, r) + "\"/>\n";
  x += "</PUnstructuredGrid>\n</VTKFile>\n";
  write_file_atomically(pvtu_path, x);
}

}  // namespace hulk::p4est
