// TOUGH MESH writer (see tough.hpp).
#include "hulk/io/tough.hpp"

#include <cstdio>
#include <cstring>
#include <map>
#include <set>

#include "hulk/common/error.hpp"
#include "hulk/hexmesh/hexmesh.hpp"
#include "hulk/io/material_numbering.hpp"

namespace hulk::io {

namespace {

constexpr std::size_t kMaxCells = 26u * 36u * 36u * 100u;

// Most precise text of v in at most 10 characters, with a decimal point.
std::string real10(double v) {
  char buf[64];
  for (int prec = 9; prec >= 1; --prec) {
    std::snprintf(buf, sizeof buf, "%.*g", prec, v);
    std::string s = buf;
    if (s.find('.') == std::string::npos) {
      const auto e = s.find('e');
      if (e == std::string::npos) s += '.';
      else s.insert(e, ".");
    }
    // "1e-05" style exponents: drop a leading zero to save a column.
    const auto e = s.find('e');
    if (e != std::string::npos && e + 2 < s.size() && s[e + 2] == '0') s.erase(e + 2, 1);
    if (s.size() <= 10) return std::string(10 - s.size(), ' ') + s;
  }
  throw ModelError("TOUGH: value " + std::to_string(v) + " does not fit 10 columns");
}

}  // namespace

std::string tough_name(std::size_t c) {
  static const char* digits36 = "0123456789ABCDEFGHIJKLMNOPQRSTUVWXYZ";
  std::string n(5, '0');
  n[4] = char('0' + c % 10);
  n[3] = char('0' + (c / 10) % 10);
  std::size_t r = c / 100;
  n[2] = digits36[r % 36];
  n[1] = digits36[(r / 36) % 36];
  n[0] = char('A' + r / (36 * 36));
  return n;
}

void write_tough(const std::string& path, const HexMesh& mesh, const WriteOptions& opts) {
  const std::size_t nc = mesh.num_cells();
  if (nc > kMaxCells)
    throw ModelError("TOUGH output '" + path + "': " + std::to_string(nc) +
                     " cells exceed the 5-character element names (at most " +
                     std::to_string(kMaxCells) + ")");
  // Material field: names if they all fit, else ROCKS sequence numbers.
  const auto& mats = mesh.materials();
  bool by_name = true;
  std::set<std::string> seen;
  for (const Material& m : mats)
    by_name &= !m.name.empty() && m.name.size() <= 5 && m.name.find(' ') == std::string::npos &&
               seen.insert(m.name).second;
  // Otherwise the ROCKS number is the material id itself (ids < 1 moved past the largest).
  const PositiveMaterialIds number(mesh);
  std::map<std::int32_t, std::string> field;
  for (const Material& m : mats) {
    if (!by_name && number(m.id) > 99)
      throw ModelError("TOUGH output '" + path + "': material '" + m.name + "' (id " +
                       std::to_string(m.id) + ") needs ROCKS number " + std::to_string(number(m.id)) +
                       " > 99; name the materials with at most 5 characters instead");
    char b[32];
    std::snprintf(b, sizeof b, "   %2lld", static_cast<long long>(number(m.id)));
    std::string s = by_name ? m.name : std::string(b);
    field[m.id] = s + std::string(5 - s.size(), ' ');
  }

  AtomicFile out(path, opts.fail_after_bytes);
  // TOUGH reads only the first 5 columns of the keyword record: the rest says what MAT holds.
  std::string head = by_name ? "ELEME -- MAT = material name" : "ELEME -- MAT = material id (ROCKS number)";
  for (const std::string& m : number.describe(mesh))
    if (!by_name) head += "; " + m;
  out.write(head.substr(0, 80) + "\n");
  std::string rec;
  for (std::size_t c = 0; c < nc; ++c) {
    const Vec3 p = mesh.cell_centre(c);
    rec = tough_name(c) + std::string(10, ' ') + field[mesh.material()[c]] +
          real10(mesh.cell_volume(c)) + std::string(20, ' ') + real10(p.x) + real10(p.y) +
          real10(p.z) + "\n";
    out.write(rec);
  }
  out.write("\nCONNE----1----*----2----*----3----*----4----*----5----*----6----*----7----*----8\n");
  mesh.for_each_face_connection([&](const FaceConnection& f) {
    const int a = f.axis;
    const double d1 = f.centre[a] - mesh.cell_centre(f.low)[a];
    const double d2 = mesh.cell_centre(f.high)[a] - f.centre[a];
    rec = tough_name(f.low) + tough_name(f.high) + std::string(15, ' ') + "    " +
          char('1' + a) + real10(d1) + real10(d2) + real10(f.area) + real10(a == 2 ? -1.0 : 0.0) +
          "\n";
    out.write(rec);
  });
  out.write("\n");
  out.commit();
}

}  // namespace hulk::io
