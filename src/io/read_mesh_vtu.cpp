// VTU reader: a small tag scanner over the XML part (the appended section may hold any bytes, so
// scanning stops at <AppendedData>), DataArrays in ascii, inline base64 binary, or appended raw
// or base64 data, with UInt32/UInt64 headers and optional vtkZLibDataCompressor blocks.
#include <zlib.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <bit>
#include <charconv>
#include <cstring>
#include <map>

#include "hulk/common/error.hpp"
#include "hulk/io/read_mesh.hpp"
#include "read_mesh_common.hpp"

namespace hulk::io {

using namespace detail;

namespace {

// Above any real mesh and far from overflowing byte counts (x 8) or 3 x points.
constexpr std::size_t kMaxValues = std::size_t(1) << 50;

// A non-negative decimal count, the whole string (std::stoull accepts "-40" and wraps).
bool parse_count(const std::string& s, std::size_t& v) {
  if (s.empty() || s[0] < '0' || s[0] > '9') return false;
  auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  return ec == std::errc() && end == s.data() + s.size() && v <= kMaxValues;
}

struct Element {
  std::string tag;
  std::map<std::string, std::string> attr;
  std::string_view text;  // content of a DataArray (inline data)
  std::string get(const std::string& k, const std::string& dflt = "") const {
    auto it = attr.find(k);
    return it == attr.end() ? dflt : it->second;
  }
};

struct DataArrayRef {
  Element e;
  std::string section;  // Points, Cells, CellData, PointData, FieldData
};

struct PieceRef {
  std::size_t points = 0, cells = 0;
  std::vector<DataArrayRef> arrays;
};

class VtuFile {
 public:
  VtuFile(std::string path) : path_(std::move(path)), buf_(load_file(path_)) { scan(); }

  std::vector<PieceRef> pieces;
  std::vector<Element> field_arrays;  // <FieldData> arrays, in file order

  // Bytes of an array (after decompression), checked against `expected` values of `t`.
  std::string bytes(const Element& e, VType t, std::size_t expected_values) const {
    const std::string fmt = e.get("format", "ascii");
    std::string out;
    if (fmt == "binary") {
      std::string raw = base64(e.text, 0, e.text.size(), e);
      out = unpack(raw.data(), raw.size(), e);
    } else if (fmt == "appended") {
      if (!has_appended_) throw err(e, "format=\"appended\" but the file has no <AppendedData>");
      std::size_t off = 0;
      if (!parse_count(e.get("offset"), off)) throw err(e, "bad or missing offset");
      if (appended_base64_) {
        if (off > app_end_ - app_) throw err(e, "offset beyond the appended data");
        const std::size_t start = app_ + off;
        auto next = std::upper_bound(offsets_.begin(), offsets_.end(), off);
        const std::size_t stop = next == offsets_.end() || *next > app_end_ - app_ ? app_end_ : app_ + *next;
        if (start > stop || stop > buf_.size()) throw err(e, "offset beyond the appended data");
        std::string raw = base64(std::string_view(buf_), start, stop, e);
        out = unpack(raw.data(), raw.size(), e);
      } else {
        if (off > buf_.size() - app_) throw err(e, "offset beyond the end of the file");
        out = unpack(buf_.data() + app_ + off, buf_.size() - app_ - off, e);
      }
    } else {
      throw err(e, "unknown format '" + fmt + "'");
    }
    const std::size_t want = expected_values == kAll ? 0 : expected_values * vtype_size(t);
    if (expected_values != kAll && (expected_values > kMaxValues || out.size() != want))
      throw err(e, "holds " + std::to_string(out.size()) + " bytes, expected " + std::to_string(want));
    if (out.size() % vtype_size(t)) throw err(e, "size is not a multiple of the value size");
    return out;
  }

  bool swap() const { return swap_; }
  const std::string& path() const { return path_; }

  InputError err(const Element& e, const std::string& what) const {
    return InputError(path_ + ": DataArray '" + e.get("Name") + "': " + what);
  }

 private:
  void scan();
  std::string base64(std::string_view s, std::size_t b, std::size_t e, const Element& el) const;
  std::uint64_t header_word(const char* p) const {
    std::uint64_t v = 0;
    if (header64_) {
      std::memcpy(&v, p, 8);
      if (swap_) v = __builtin_bswap64(v);
    } else {
      std::uint32_t w;
      std::memcpy(&w, p, 4);
      if (swap_) w = __builtin_bswap32(w);
      v = w;
    }
    return v;
  }
  std::string unpack(const char* p, std::size_t avail, const Element& e) const;

  std::string path_;
  std::string buf_;
  bool swap_ = false, header64_ = false, zlib_ = false;
  bool has_appended_ = false, appended_base64_ = false;
  std::size_t app_ = 0, app_end_ = 0;
  std::vector<std::size_t> offsets_;  // sorted appended offsets (base64 array ends)
};

// Header (byte count, or the zlib block table) + payload -> payload bytes.
std::string VtuFile::unpack(const char* p, std::size_t avail, const Element& e) const {
  const std::size_t hw = header64_ ? 8 : 4;
  if (!zlib_) {
    if (avail < hw) throw err(e, "truncated header");
    const std::uint64_t n = header_word(p);
    if (n > avail - hw) throw err(e, "truncated: header says " + std::to_string(n) + " bytes");
    return std::string(p + hw, p + hw + n);
  }
  if (avail < 3 * hw) throw err(e, "truncated compression header");
  const std::uint64_t nb = header_word(p), bs = header_word(p + hw), last = header_word(p + 2 * hw);
  if (nb > (avail - 3 * hw) / hw) throw err(e, "truncated compression header");
  const std::size_t head = (3 + nb) * hw;
  std::vector<std::uint64_t> cs(nb);
  std::uint64_t total = 0;  // stays <= avail - head: each block is checked against what is left
  for (std::uint64_t b = 0; b < nb; ++b) {
    cs[b] = header_word(p + (3 + b) * hw);
    if (cs[b] > avail - head - total) throw err(e, "truncated compressed data (block " + std::to_string(b) + ")");
    total += cs[b];
  }
  if (nb && (bs == 0 || last > bs)) throw err(e, "implausible compression header (block size " + std::to_string(bs) + ")");
  // Deflate expands at most ~1032:1, so a header claiming more than that of its compressed
  // bytes is refused before the allocation it would drive.
  for (std::uint64_t b = 0; b < nb; ++b) {
    const std::uint64_t size = b + 1 == nb && last ? last : bs;
    if (size > 1032 * cs[b] + 64)
      throw err(e, "zlib block " + std::to_string(b) + " claims " + std::to_string(size) + " bytes from " +
                       std::to_string(cs[b]) + " compressed (more than deflate can expand)");
  }
  const std::uint64_t full = nb == 0 ? 0 : (nb - 1) * bs + (last ? last : bs);
  std::string out(full, '\0');
  const char* src = p + head;
  std::uint64_t pos = 0;
  for (std::uint64_t b = 0; b < nb; ++b) {
    uLongf len = static_cast<uLongf>(b + 1 == nb && last ? last : bs);
    const uLongf want = len;
    if (uncompress(reinterpret_cast<Bytef*>(out.data() + pos), &len,
                   reinterpret_cast<const Bytef*>(src), static_cast<uLong>(cs[b])) != Z_OK ||
        len != want)
      throw err(e, "zlib block " + std::to_string(b) + " does not decompress");
    src += cs[b];
    pos += want;
  }
  return out;
}

// Base64 that may be several padded streams back to back (VTK encodes header and data apart).
std::string VtuFile::base64(std::string_view s, std::size_t b, std::size_t e, const Element& el) const {
  static const auto table = [] {
    std::array<signed char, 256> t{};
    t.fill(-1);
    const char* a = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    for (int i = 0; i < 64; ++i) t[static_cast<unsigned char>(a[i])] = static_cast<signed char>(i);
    return t;
  }();
  std::string out;
  out.reserve((e - b) / 4 * 3 + 3);
  std::uint32_t acc = 0;
  int n = 0;
  for (std::size_t i = b; i < e; ++i) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    if (c == '=') {
      // Padding closes a quantum: emit the bytes it holds and start a new stream.
      if (n == 2) out.push_back(static_cast<char>(acc >> 4));
      else if (n == 3) {
        out.push_back(static_cast<char>(acc >> 10));
        out.push_back(static_cast<char>((acc >> 2) & 0xff));
      }
      acc = 0;
      n = 0;
      continue;
    }
    const int v = table[c];
    if (v < 0) {
      if (c == ' ' || c == '\n' || c == '\r' || c == '\t') continue;
      throw err(el, "invalid base64 character");
    }
    acc = (acc << 6) | static_cast<std::uint32_t>(v);
    if (++n == 4) {
      out.push_back(static_cast<char>(acc >> 16));
      out.push_back(static_cast<char>((acc >> 8) & 0xff));
      out.push_back(static_cast<char>(acc & 0xff));
      acc = 0;
      n = 0;
    }
  }
  if (n == 1) throw err(el, "truncated base64 data");
  if (n == 2) out.push_back(static_cast<char>(acc >> 4));
  if (n == 3) {
    out.push_back(static_cast<char>(acc >> 10));
    out.push_back(static_cast<char>((acc >> 2) & 0xff));
  }
  return out;
}

void VtuFile::scan() {
  // A truncated file loses its closing tag (arrays that are never decoded would hide it).
  {
    std::size_t e = buf_.size();
    while (e > 0 && std::isspace(static_cast<unsigned char>(buf_[e - 1]))) --e;
    if (buf_.compare(0, 5, "<?xml") != 0 && buf_.find("<VTKFile") == std::string::npos)
      throw InputError(path_ + ": not a VTK XML file (no <VTKFile>)");
    if (e < 10 || buf_.compare(e - 10, 10, "</VTKFile>") != 0)
      throw InputError(path_ + ": truncated (no closing </VTKFile>)");
  }
  std::size_t xml_end = buf_.size();
  if (std::size_t a = buf_.find("<AppendedData"); a != std::string::npos) {
    xml_end = a;
    const std::size_t gt = buf_.find('>', a);
    if (gt == std::string::npos) throw InputError(path_ + ": unterminated <AppendedData>");
    const std::string head = buf_.substr(a, gt - a);
    appended_base64_ = head.find("base64") != std::string::npos;
    const std::size_t us = buf_.find('_', gt);
    if (us == std::string::npos) throw InputError(path_ + ": <AppendedData> without '_' marker");
    has_appended_ = true;
    app_ = us + 1;
    app_end_ = app_;
    if (appended_base64_) {
      while (app_end_ < buf_.size() && buf_[app_end_] != '<') ++app_end_;
    }
  }
  const std::string_view x(buf_.data(), xml_end);
  std::vector<std::string> stack;
  bool seen_root = false;
  std::size_t i = 0;
  while ((i = x.find('<', i)) != std::string_view::npos) {
    if (x.substr(i, 4) == "<!--") {
      const std::size_t e = x.find("-->", i);
      if (e == std::string_view::npos) throw InputError(path_ + ": unterminated XML comment");
      i = e + 3;
      continue;
    }
    if (x.substr(i, 2) == "<?") {
      i = x.find("?>", i);
      if (i == std::string_view::npos) throw InputError(path_ + ": bad XML declaration");
      continue;
    }
    const std::size_t gt = x.find('>', i);
    if (gt == std::string_view::npos) throw InputError(path_ + ": unterminated XML tag");
    std::string_view tag = x.substr(i + 1, gt - i - 1);
    i = gt + 1;
    if (!tag.empty() && tag[0] == '/') {
      if (!stack.empty()) stack.pop_back();
      continue;
    }
    const bool self_close = !tag.empty() && tag.back() == '/';
    if (self_close) tag.remove_suffix(1);
    Element e;
    std::size_t k = 0;
    while (k < tag.size() && !std::isspace(static_cast<unsigned char>(tag[k]))) ++k;
    e.tag = std::string(tag.substr(0, k));
    while (k < tag.size()) {
      while (k < tag.size() && std::isspace(static_cast<unsigned char>(tag[k]))) ++k;
      const std::size_t eq = tag.find('=', k);
      if (eq == std::string_view::npos) break;
      std::string key(tag.substr(k, eq - k));
      while (!key.empty() && std::isspace(static_cast<unsigned char>(key.back()))) key.pop_back();
      std::size_t q = eq + 1;
      while (q < tag.size() && std::isspace(static_cast<unsigned char>(tag[q]))) ++q;
      if (q >= tag.size() || (tag[q] != '"' && tag[q] != '\''))
        throw InputError(path_ + ": malformed XML attribute in <" + e.tag + ">");
      const std::size_t close = tag.find(tag[q], q + 1);
      if (close == std::string_view::npos) throw InputError(path_ + ": unterminated XML attribute");
      e.attr[key] = std::string(tag.substr(q + 1, close - q - 1));
      k = close + 1;
    }
    if (e.tag == "VTKFile") {
      seen_root = true;
      if (e.get("type") != "UnstructuredGrid")
        throw InputError(path_ + ": VTKFile type '" + e.get("type") + "' (only UnstructuredGrid is read)");
      swap_ = (e.get("byte_order", "LittleEndian") == "BigEndian") != (std::endian::native == std::endian::big);
      const std::string ht = e.get("header_type", "UInt32");
      if (ht != "UInt32" && ht != "UInt64") throw InputError(path_ + ": header_type '" + ht + "'");
      header64_ = ht == "UInt64";
      const std::string comp = e.get("compressor");
      if (!comp.empty() && comp != "vtkZLibDataCompressor")
        throw InputError(path_ + ": compressor '" + comp + "' not supported (only vtkZLibDataCompressor)");
      zlib_ = !comp.empty();
    } else if (e.tag == "Piece") {
      PieceRef p;
      if (!parse_count(e.get("NumberOfPoints", "0"), p.points) || !parse_count(e.get("NumberOfCells", "0"), p.cells))
        throw InputError(path_ + ": bad NumberOfPoints/NumberOfCells '" + e.get("NumberOfPoints") + "'/'" +
                         e.get("NumberOfCells") + "'");
      pieces.push_back(std::move(p));
    } else if (e.tag == "DataArray") {
      if (!self_close) {
        const std::size_t end = x.find("</DataArray", i);
        if (end == std::string_view::npos) throw InputError(path_ + ": unterminated <DataArray>");
        e.text = x.substr(i, end - i);
        i = end;
      }
      const std::string section = stack.empty() ? "" : stack.back();
      if (section == "FieldData") field_arrays.push_back(e);
      else if (!pieces.empty()) pieces.back().arrays.push_back({e, section});
      if (e.get("format") == "appended") {
        std::size_t off = 0;
        if (!parse_count(e.get("offset"), off))
          throw InputError(path_ + ": DataArray '" + e.get("Name") + "' has a bad offset '" + e.get("offset") + "'");
        offsets_.push_back(off);
      }
    }
    if (!self_close) stack.push_back(e.tag);
  }
  if (!seen_root) throw InputError(path_ + ": not a VTK XML file (no <VTKFile>)");
  std::sort(offsets_.begin(), offsets_.end());
}

VType array_type(const VtuFile& f, const Element& e) {
  VType t;
  if (!vtype_from_vtu(e.get("type"), t)) throw f.err(e, "unsupported type '" + e.get("type") + "'");
  return t;
}

int components(const Element& e) {
  const std::string c = e.get("NumberOfComponents", "1");
  try {
    return std::stoi(c);
  } catch (...) {
    return -1;
  }
}

template <class T>
void values(const VtuFile& f, const Element& e, std::size_t expected, std::vector<T>& out) {
  const VType t = array_type(f, e);
  const std::string name = f.path() + ": DataArray '" + e.get("Name") + "'";
  if (e.get("format", "ascii") == "ascii") {
    std::size_t pos = 0;
    const std::size_t before = out.size();
    if constexpr (std::is_same_v<T, double>)
      parse_ascii(e.text, pos, expected, false, &out, nullptr, name);
    else
      parse_ascii(e.text, pos, expected, !vtype_is_float(t), nullptr, &out, name);
    if (expected == kAll) return;
    std::size_t p2 = pos;
    std::vector<double> extra;
    parse_ascii(e.text, p2, kAll, false, &extra, nullptr, name);
    if (!extra.empty() || out.size() - before != expected)
      throw f.err(e, "holds more than the expected " + std::to_string(expected) + " values");
    return;
  }
  const std::string b = f.bytes(e, t, expected);
  if constexpr (std::is_same_v<T, double>)
    convert(b.data(), b.size() / vtype_size(t), t, f.swap(), out);
  else
    convert(b.data(), b.size() / vtype_size(t), t, f.swap(), out, name);
}

// XML attribute text with the five predefined entities replaced (names are written escaped).
std::string xml_unescape(const std::string& s) {
  static const std::pair<const char*, char> entities[] = {
      {"&amp;", '&'}, {"&lt;", '<'}, {"&gt;", '>'}, {"&quot;", '"'}, {"&apos;", '\''}};
  std::string out;
  for (std::size_t i = 0; i < s.size();) {
    bool replaced = false;
    if (s[i] == '&')
      for (const auto& [ent, c] : entities)
        if (s.compare(i, std::strlen(ent), ent) == 0) {
          out += c;
          i += std::strlen(ent);
          replaced = true;
          break;
        }
    if (!replaced) out += s[i++];
  }
  return out;
}

// Field data arrays holding a single integer: material id -> name.
std::map<int, std::string> material_names(const VtuFile& f) {
  std::map<int, std::string> names;
  for (const Element& e : f.field_arrays) {
    VType t;
    if (!vtype_from_vtu(e.get("type"), t) || vtype_is_float(t) || e.get("NumberOfTuples", "1") != "1" ||
        components(e) != 1)
      continue;
    std::vector<std::int64_t> v;
    try {
      values(f, e, 1, v);
    } catch (const InputError&) {
      continue;  // not a material name array: field data of another kind
    }
    if (v.size() == 1) names.emplace(static_cast<int>(v[0]), xml_unescape(e.get("Name")));
  }
  return names;
}

}  // namespace

ReadMesh read_vtu(const std::string& path, const ReadMeshOptions& opts) {
  VtuFile f(path);
  if (f.pieces.empty()) throw InputError(path + ": no <Piece> in the UnstructuredGrid");
  CellLists L;
  // Cell arrays across pieces: name -> (piece, element) list, decoded on demand.
  std::map<std::string, std::vector<const Element*>> cell_arrays;
  std::vector<std::size_t> piece_cells;
  for (const PieceRef& p : f.pieces) {
    const std::int64_t point_base = static_cast<std::int64_t>(L.points.size());
    const std::int64_t conn_base = static_cast<std::int64_t>(L.conn.size());
    const Element *pts = nullptr, *conn = nullptr, *offs = nullptr, *types = nullptr;
    for (const DataArrayRef& a : p.arrays) {
      const std::string n = a.e.get("Name");
      if (a.section == "Points" && !pts) pts = &a.e;
      if (a.section == "Cells") {
        if (n == "connectivity") conn = &a.e;
        else if (n == "offsets") offs = &a.e;
        else if (n == "types") types = &a.e;
      }
    }
    if (p.points && !pts) throw InputError(path + ": a Piece has no <Points> array");
    if (p.cells && (!conn || !offs || !types))
      throw InputError(path + ": a Piece lacks connectivity, offsets or types");
    if (pts) {
      if (components(*pts) != 3) throw f.err(*pts, "points need 3 components");
      if (pts->get("type") == "Float32") L.float32_points = true;
      std::vector<double> xyz;
      values(f, *pts, 3 * p.points, xyz);
      L.points.resize(point_base + p.points);
      static_assert(sizeof(Vec3) == 3 * sizeof(double));
      if (!xyz.empty())  // memcpy from a null pointer is undefined even for 0 bytes
        std::memcpy(static_cast<void*>(L.points.data() + point_base), xyz.data(), xyz.size() * sizeof(double));
    }
    if (p.cells) {
      std::vector<std::int64_t> o, c, t;
      values(f, *offs, p.cells, o);
      values(f, *types, p.cells, t);
      values(f, *conn, kAll, c);
      if (L.types.empty()) {  // first piece: no copies of the big arrays
        L.conn = std::move(c), L.offsets = std::move(o), L.types = std::move(t);
      } else {
        // Range first: adding the bases to arbitrary 64-bit values could overflow.
        for (auto& v : c) {
          if (v < 0 || static_cast<std::uint64_t>(v) >= p.points)
            throw InputError(path + ": a piece's connectivity refers to point " + std::to_string(v) + " of " +
                             std::to_string(p.points));
          v += point_base;
        }
        for (auto& v : o) {
          if (v < 0 || static_cast<std::uint64_t>(v) > c.size())
            throw InputError(path + ": a piece's offset " + std::to_string(v) + " is beyond its " +
                             std::to_string(c.size()) + " connectivity entries");
          v += conn_base;
        }
        L.conn.insert(L.conn.end(), c.begin(), c.end());
        L.offsets.insert(L.offsets.end(), o.begin(), o.end());
        L.types.insert(L.types.end(), t.begin(), t.end());
      }
    }
    for (const DataArrayRef& a : p.arrays)
      if (a.section == "CellData") cell_arrays[a.e.get("Name")].push_back(&a.e);
    piece_cells.push_back(p.cells);
  }
  for (const DataArrayRef& a : f.pieces.front().arrays)
    if (a.section == "CellData") L.cell_arrays.push_back(a.e.get("Name"));
  L.decode_cell_array = [&](const std::string& name) {
    const auto& list = cell_arrays.at(name);
    if (list.size() != f.pieces.size())
      throw InputError(path + ": cell array '" + name + "' is missing from some pieces");
    std::vector<std::int64_t> out;
    for (std::size_t k = 0; k < list.size(); ++k) {
      if (components(*list[k]) != 1) throw f.err(*list[k], "a material array needs 1 component");
      values(f, *list[k], piece_cells[k], out);
    }
    return out;
  };
  ReadMesh out;
  out.path = path;
  out.format = "vtu";
  assemble(L, opts, out);
  out.material_names = material_names(f);
  return out;
}

}  // namespace hulk::io
