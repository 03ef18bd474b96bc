// Legacy VTK reader (DataFile 2.0 to 5.1, ASCII or BINARY big-endian, UNSTRUCTURED_GRID).
// Keyword lines are read whole; data follows each keyword line. Cell attributes are located
// during the scan and only the material array is decoded.
#include <bit>
#include <cctype>
#include <map>
#include <sstream>

#include "hulk/common/error.hpp"
#include "hulk/io/read_mesh.hpp"
#include "read_mesh_common.hpp"

namespace hulk::io {

using namespace detail;

namespace {

// Legacy VTK array names cannot hold spaces: the writer encodes other characters as %XX.
std::string decode_name(const std::string& s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '%' && i + 2 < s.size() && std::isxdigit(static_cast<unsigned char>(s[i + 1])) &&
        std::isxdigit(static_cast<unsigned char>(s[i + 2]))) {
      out += static_cast<char>(std::stoi(s.substr(i + 1, 2), nullptr, 16));
      i += 2;
    } else {
      out += s[i];
    }
  }
  return out;
}

struct ArrayAt {
  VType type;
  std::size_t count = 0;  // values
  std::size_t pos = 0;    // data start in the buffer
};

class Legacy {
 public:
  explicit Legacy(std::string path) : path_(std::move(path)), buf_(load_file(path_)) {}

  InputError err(const std::string& what) const {
    // Line number of the current position, for the message.
    std::size_t line = 1;
    for (std::size_t i = 0; i < pos_ && i < buf_.size(); ++i) line += buf_[i] == '\n';
    return InputError(path_ + ": line " + std::to_string(line) + ": " + what);
  }

  // Next non-empty line, split into tokens; empty vector at the end of the file.
  std::vector<std::string> line() {
    while (pos_ < buf_.size()) {
      std::size_t e = buf_.find('\n', pos_);
      if (e == std::string::npos) e = buf_.size();
      std::istringstream ss(buf_.substr(pos_, e - pos_));
      pos_ = std::min(e + 1, buf_.size());
      std::vector<std::string> t;
      for (std::string w; ss >> w;) t.push_back(w);
      if (!t.empty()) return t;
    }
    return {};
  }
  bool next_line_starts(std::string_view word) const {
    std::size_t p = pos_;
    while (p < buf_.size() && std::isspace(static_cast<unsigned char>(buf_[p]))) ++p;
    return std::string_view(buf_).substr(p, word.size()) == word;
  }
  std::string raw_line() {
    std::size_t e = buf_.find('\n', pos_);
    if (e == std::string::npos) e = buf_.size();
    std::string s = buf_.substr(pos_, e - pos_);
    pos_ = std::min(e + 1, buf_.size());
    return s;
  }

  std::size_t number(const std::string& s) const {
    std::size_t used = 0, v = 0;
    try {
      v = std::stoull(s, &used);
    } catch (...) {
      used = 0;
    }
    if (used != s.size() || s[0] == '-' || s[0] == '+') throw err("expected a count, found '" + s + "'");
    // Every value takes at least one byte of the file: a larger count is a corrupt header, and
    // refusing it here keeps count x components and count x size from overflowing.
    if (v > buf_.size())
      throw err("count " + s + " exceeds what a file of " + std::to_string(buf_.size()) + " bytes can hold");
    return v;
  }
  // a x b for two counts, refused when it exceeds what the file can hold.
  std::size_t product(std::size_t a, std::size_t b) const {
    if (a != 0 && b > buf_.size() / a)
      throw err(std::to_string(a) + " x " + std::to_string(b) + " values exceed what a file of " +
                std::to_string(buf_.size()) + " bytes can hold");
    return a * b;
  }
  VType type(const std::string& s) const {
    VType t;
    if (!vtype_from_legacy(s, t)) throw err("unsupported data type '" + s + "'");
    return t;
  }

  ArrayAt here(VType t, std::size_t n) const { return {t, n, pos_}; }

  // Reads (or, with neither output, skips) n values of type t at the current position.
  void values(VType t, std::size_t n, std::vector<double>* reals, std::vector<std::int64_t>* ints) {
    const std::string what = path_ + ": data";
    if (binary_) {
      if (n > buf_.size() || n * vtype_size(t) > buf_.size() - pos_) throw err("truncated binary data");
      const std::size_t bytes = n * vtype_size(t);
      const bool swap = std::endian::native == std::endian::little;
      if (reals) convert(buf_.data() + pos_, n, t, swap, *reals);
      if (ints) convert(buf_.data() + pos_, n, t, swap, *ints, what);
      pos_ += bytes;
    } else if (reals || ints) {
      parse_ascii(buf_, pos_, n, !vtype_is_float(t), reals, ints, what);
    } else {
      for (std::size_t k = 0; k < n; ++k) {
        while (pos_ < buf_.size() && std::isspace(static_cast<unsigned char>(buf_[pos_]))) ++pos_;
        if (pos_ == buf_.size()) throw err("truncated ASCII data");
        while (pos_ < buf_.size() && !std::isspace(static_cast<unsigned char>(buf_[pos_]))) ++pos_;
      }
    }
  }
  std::vector<std::int64_t> decode(const ArrayAt& a) {
    const std::size_t save = pos_;
    pos_ = a.pos;
    std::vector<std::int64_t> v;
    values(a.type, a.count, nullptr, &v);
    pos_ = save;
    return v;
  }

  void set_binary(bool b) { binary_ = b; }
  bool binary() const { return binary_; }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::string buf_;
  std::size_t pos_ = 0;
  bool binary_ = false;
};

}  // namespace

ReadMesh read_vtk_legacy(const std::string& path, const ReadMeshOptions& opts) {
  Legacy f(path);
  const std::string head = f.raw_line();
  if (head.rfind("# vtk DataFile Version", 0) != 0) throw InputError(path + ": not a legacy VTK file");
  int major = 0;
  try {
    major = std::stoi(head.substr(22));
  } catch (...) {
    throw InputError(path + ": bad version line '" + head + "'");
  }
  f.raw_line();  // title
  auto enc = f.line();
  if (enc.empty() || (enc[0] != "ASCII" && enc[0] != "BINARY"))
    throw f.err("expected ASCII or BINARY");
  f.set_binary(enc[0] == "BINARY");
  auto ds = f.line();
  if (ds.size() < 2 || ds[0] != "DATASET") throw f.err("expected DATASET");
  if (ds[1] != "UNSTRUCTURED_GRID") throw f.err("DATASET " + ds[1] + " (only UNSTRUCTURED_GRID is read)");

  CellLists L;
  std::map<std::string, ArrayAt> cell_arrays;
  std::map<int, std::string> material_names;
  enum { None, Cell, Point } mode = None;
  std::size_t count = 0;  // tuples of the current attribute section
  std::size_t ncells = 0;
  bool have_points = false, have_cells = false, have_types = false;
  auto attribute = [&](const std::string& name, VType t, std::size_t comps) {
    if (mode == Cell && comps == 1 && !cell_arrays.count(name)) {
      cell_arrays[name] = f.here(t, count);
      L.cell_arrays.push_back(name);
    }
    f.values(t, f.product(count, comps), nullptr, nullptr);
  };
  for (auto t = f.line(); !t.empty(); t = f.line()) {
    const std::string& k = t[0];
    auto need = [&](std::size_t n) {
      if (t.size() < n) throw f.err(k + ": missing fields");
    };
    if (k == "POINTS") {
      need(3);
      const std::size_t n = f.number(t[1]);
      const VType ty = f.type(t[2]);
      L.float32_points = ty == VType::Float32;
      std::vector<double> xyz;
      f.values(ty, f.product(3, n), &xyz, nullptr);
      L.points.resize(n);
      for (std::size_t i = 0; i < n; ++i) L.points[i] = {xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]};
      have_points = true;
    } else if (k == "CELLS") {
      need(3);
      const std::size_t a = f.number(t[1]), b = f.number(t[2]);
      if (major >= 5 || f.next_line_starts("OFFSETS")) {
        auto o = f.line();
        if (o.size() < 2 || o[0] != "OFFSETS") throw f.err("expected OFFSETS");
        std::vector<std::int64_t> off;
        f.values(f.type(o[1]), a, nullptr, &off);
        auto c = f.line();
        if (c.size() < 2 || c[0] != "CONNECTIVITY") throw f.err("expected CONNECTIVITY");
        f.values(f.type(c[1]), b, nullptr, &L.conn);
        if (off.empty() || off[0] != 0) throw f.err("OFFSETS must start at 0");
        L.offsets.assign(off.begin() + 1, off.end());
        ncells = a ? a - 1 : 0;
      } else {
        std::vector<std::int64_t> raw;
        f.values(VType::Int32, b, nullptr, &raw);
        L.conn.reserve(b);
        L.offsets.reserve(a);
        std::size_t p = 0;
        for (std::size_t c = 0; c < a; ++c) {
          if (p >= raw.size() || raw[p] < 0 || static_cast<std::size_t>(raw[p]) > raw.size() - p - 1)
            throw f.err("CELLS list is inconsistent with its size");
          const std::size_t m = static_cast<std::size_t>(raw[p]);
          L.conn.insert(L.conn.end(), raw.begin() + p + 1, raw.begin() + p + 1 + m);
          L.offsets.push_back(static_cast<std::int64_t>(L.conn.size()));
          p += m + 1;
        }
        ncells = a;
      }
      have_cells = true;
    } else if (k == "CELL_TYPES") {
      need(2);
      const std::size_t n = f.number(t[1]);
      f.values(VType::Int32, n, nullptr, &L.types);
      have_types = true;
    } else if (k == "CELL_DATA" || k == "POINT_DATA") {
      need(2);
      mode = k == "CELL_DATA" ? Cell : Point;
      count = f.number(t[1]);
      if (mode == Cell && have_cells && count != ncells)
        throw f.err("CELL_DATA " + t[1] + " for " + std::to_string(ncells) + " cells");
    } else if (k == "SCALARS") {
      need(3);
      const std::size_t comps = t.size() > 3 ? f.number(t[3]) : 1;
      if (f.next_line_starts("LOOKUP_TABLE")) f.line();
      attribute(t[1], f.type(t[2]), comps);
    } else if (k == "LOOKUP_TABLE") {
      need(3);
      f.values(f.binary() ? VType::UInt8 : VType::Float32, f.product(4, f.number(t[2])), nullptr, nullptr);
    } else if (k == "COLOR_SCALARS") {
      need(3);
      f.values(f.binary() ? VType::UInt8 : VType::Float32, f.product(count, f.number(t[2])), nullptr, nullptr);
    } else if (k == "VECTORS" || k == "NORMALS" || k == "TENSORS" || k == "TENSORS6") {
      need(3);
      const std::size_t comps = k == "TENSORS" ? 9 : (k == "TENSORS6" ? 6 : 3);
      f.values(f.type(t[2]), f.product(count, comps), nullptr, nullptr);
    } else if (k == "TEXTURE_COORDINATES") {
      need(4);
      f.values(f.type(t[3]), f.product(count, f.number(t[2])), nullptr, nullptr);
    } else if (k == "FIELD") {
      need(3);
      const std::size_t arrays = f.number(t[2]);
      for (std::size_t a = 0; a < arrays; ++a) {
        auto d = f.line();
        if (d.size() < 4) throw f.err("FIELD array: expected 'name components tuples type'");
        const std::size_t comps = f.number(d[1]), tuples = f.number(d[2]);
        const VType ty = f.type(d[3]);
        if (mode == Cell && comps == 1 && tuples == count && !cell_arrays.count(d[0])) {
          cell_arrays[d[0]] = f.here(ty, tuples);
          L.cell_arrays.push_back(d[0]);
        }
        if (mode == None && comps == 1 && tuples == 1 && !vtype_is_float(ty)) {
          std::vector<std::int64_t> id;  // a material name array of this project's writer
          f.values(ty, 1, nullptr, &id);
          material_names.emplace(static_cast<int>(id[0]), decode_name(d[0]));
        } else {
          f.values(ty, f.product(comps, tuples), nullptr, nullptr);
        }
        if (f.next_line_starts("METADATA")) {
          f.line();
          while (!f.raw_line().empty()) {
          }
        }
      }
    } else if (k == "METADATA") {
      // Information keys written by VTK 9: a block ending at an empty line.
      while (true) {
        std::string s = f.raw_line();
        if (s.find_first_not_of(" \t\r") == std::string::npos) break;
      }
    } else {
      throw f.err("unknown keyword '" + k + "'");
    }
  }
  if (!have_points) throw InputError(path + ": no POINTS section");
  if (!have_cells || !have_types) throw InputError(path + ": no CELLS / CELL_TYPES section");
  L.decode_cell_array = [&](const std::string& name) { return f.decode(cell_arrays.at(name)); };
  ReadMesh out;
  out.path = path;
  out.format = "vtk";
  assemble(L, opts, out);
  out.material_names = std::move(material_names);
  return out;
}

}  // namespace hulk::io
