// STL reader/writer. The reader is written for hostile input: every defect is reported with the
// file and a byte offset or line, and a header count never drives an allocation on its own.
#include "hulk/surface_io/stl.hpp"

#include <bit>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string_view>

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include "hulk/common/error.hpp"

namespace hulk {
namespace {

// The whole file, memory-mapped (no copy) when it is a regular file.
class FileBytes {
 public:
  explicit FileBytes(const std::string& path) {
    int fd = ::open(path.c_str(), O_RDONLY);
    if (fd < 0) throw InputError(path + ": cannot open file: " + std::strerror(errno));
    struct stat st {};
    if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
      ::close(fd);
      throw InputError(path + ": not a regular file");
    }
    size_ = static_cast<std::size_t>(st.st_size);
    if (size_ > 0) {
      void* m = ::mmap(nullptr, size_, PROT_READ, MAP_PRIVATE | MAP_POPULATE, fd, 0);
      if (m == MAP_FAILED) {
        ::close(fd);
        throw InputError(path + ": cannot map file: " + std::strerror(errno));
      }
      map_ = static_cast<const char*>(m);
    }
    ::close(fd);
  }
  ~FileBytes() {
    if (map_) ::munmap(const_cast<char*>(map_), size_);
  }
  FileBytes(const FileBytes&) = delete;
  FileBytes& operator=(const FileBytes&) = delete;
  std::string_view view() const { return {map_ ? map_ : "", size_}; }

 private:
  const char* map_ = nullptr;
  std::size_t size_ = 0;
};

// Open-addressing hash on the exact bit patterns of the coordinates (-0.0 folded into +0.0).
// A slot holds the point index and 32 bits of its hash, so most probes never touch the points.
class Welder {
 public:
  explicit Welder(std::vector<Vec3>& points) : points_(points) { reserve(points.size() + 1024); }
  void reserve(std::size_t n) {
    std::size_t cap = 1;
    while (cap < n * 2) cap <<= 1;
    if (cap <= slots_.size()) return;
    slots_.assign(cap, kEmpty);
    mask_ = cap - 1;
    for (std::uint32_t i = 0; i < points_.size(); ++i) {
      std::uint64_t h = hash(points_[i]);
      std::size_t at = h & mask_;
      while (slots_[at] != kEmpty) at = (at + 1) & mask_;
      slots_[at] = slot(i, h);
    }
  }
  static Vec3 canonical(Vec3 p) {
    for (int i = 0; i < 3; ++i)
      if (p[i] == 0.0) p[i] = 0.0;
    return p;
  }
  // Hashes a canonical point and prefetches its home slot.
  std::uint64_t prefetch(Vec3 p) const {
    std::uint64_t h = hash(p);
    __builtin_prefetch(slots_.data() + (h & mask_));
    return h;
  }
  std::uint32_t index_of(Vec3 p) {
    p = canonical(p);
    return index_of(p, hash(p));
  }
  // p canonical, h = hash(p).
  std::uint32_t index_of(Vec3 p, std::uint64_t h) {
    if ((points_.size() + 1) * 2 > slots_.size()) {
      reserve(points_.size() * 2 + 1024);
    }
    // Neighbouring triangles share corners: a small cache of recent points avoids most misses
    // in the big table.
    Recent& r = recent_[(h >> 20) & (kRecent - 1)];
    if (r.hash == h && points_[r.id] == p) return r.id;
    auto tag = static_cast<std::uint32_t>(h >> 32);
    std::size_t at = h & mask_;
    while (true) {
      std::uint64_t s = slots_[at];
      if (s == kEmpty) {
        auto id = static_cast<std::uint32_t>(points_.size());
        points_.push_back(p);
        slots_[at] = slot(id, h);
        r = {h, id};
        return id;
      }
      auto id = static_cast<std::uint32_t>(s);
      if (static_cast<std::uint32_t>(s >> 32) == tag && points_[id] == p) {
        r = {h, id};
        return id;
      }
      at = (at + 1) & mask_;
    }
  }

 private:
  static constexpr std::uint64_t kEmpty = ~0ull;
  static std::uint64_t slot(std::uint32_t id, std::uint64_t h) { return (h & 0xffffffff00000000ull) | id; }
  static std::uint64_t hash(Vec3 p) {
    std::uint64_t h = std::bit_cast<std::uint64_t>(p.x) * 0x9e3779b97f4a7c15ull;
    h ^= std::bit_cast<std::uint64_t>(p.y) * 0xc2b2ae3d27d4eb4full + (h >> 29);
    h ^= std::bit_cast<std::uint64_t>(p.z) * 0x165667b19e3779f9ull + (h >> 31);
    h ^= h >> 32;
    h *= 0xd6e8feb86659fd93ull;
    return h ^ (h >> 29);
  }
  struct Recent {
    std::uint64_t hash = 0;
    std::uint32_t id = 0;
  };
  static constexpr std::size_t kRecent = 4096;
  std::vector<Vec3>& points_;
  std::vector<Recent> recent_ = std::vector<Recent>(kRecent, Recent{~0ull, 0});
  std::vector<std::uint64_t> slots_;
  std::size_t mask_ = 0;
};

bool finite(Vec3 p) { return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z); }

std::string file_stem(const std::string& path) { return std::filesystem::path(path).stem().string(); }

// A binary file starting with "solid" is common; text is recognised by its structure instead.
bool looks_ascii(std::string_view data) {
  std::size_t i = 0;
  while (i < data.size() && std::isspace(static_cast<unsigned char>(data[i]))) ++i;
  if (data.size() - i < 5) return false;
  for (int k = 0; k < 5; ++k)
    if (std::tolower(static_cast<unsigned char>(data[i + k])) != "solid"[k]) return false;
  std::size_t probe = std::min<std::size_t>(data.size(), 4096);
  for (std::size_t k = 0; k < probe; ++k) {
    unsigned char c = static_cast<unsigned char>(data[k]);
    if (c == 0 || (c < 32 && !std::isspace(c))) return false;
  }
  std::string head(data.substr(0, probe));
  for (auto& c : head) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return head.find("facet") != std::string::npos || head.find("endsolid") != std::string::npos;
}

TriangleSoup parse_binary(const std::string& path, std::string_view data, StlReadInfo& info) {
  if (data.size() < 84)
    throw InputError(path + ": not an STL file: " + std::to_string(data.size()) +
                     " bytes is shorter than a binary STL header (84 bytes) and it is not ASCII STL");
  std::uint32_t count;
  std::memcpy(&count, data.data() + 80, 4);
  std::uint64_t expected = 84ull + 50ull * count;
  if (expected > data.size()) {
    std::uint64_t complete = (data.size() - 84) / 50;
    throw InputError(path + ": truncated binary STL: header says " + std::to_string(count) +
                     " triangles (" + std::to_string(expected) + " bytes) but the file has " +
                     std::to_string(data.size()) + " bytes; record " + std::to_string(complete) +
                     " at byte offset " + std::to_string(84 + 50 * complete) + " is incomplete");
  }
  if (expected < data.size())
    throw InputError(path + ": binary STL triangle count " + std::to_string(count) +
                     " disagrees with the file size: " + std::to_string(count) + " triangles need " +
                     std::to_string(expected) + " bytes, the file has " + std::to_string(data.size()) +
                     " (extra data from byte offset " + std::to_string(expected) + ")");
  if (count == 0) throw InputError(path + ": binary STL holds zero triangles");
  TriangleSoup soup;
  soup.files = {path};
  soup.name = file_stem(path);
  soup.patch_names = {soup.name};
  soup.file_of_patch = {0};
  soup.triangles.resize(count);
  soup.patch.assign(count, 0);
  soup.points.reserve(count / 2 + 16);
  Welder welder(soup.points);
  welder.reserve(count / 2 + 16);
  // Corners are hashed a block ahead and their table slots prefetched: the table probe is a
  // cache miss per new vertex, which dominates the read otherwise.
  constexpr std::uint32_t kBlock = 16;
  Vec3 corner[3 * kBlock];
  std::uint64_t hashes[3 * kBlock];
  for (std::uint32_t first = 0; first < count; first += kBlock) {
    std::uint32_t n = std::min(kBlock, count - first);
    const char* rec = data.data() + 84 + 50ull * first;
    for (std::uint32_t t = 0; t < n; ++t, rec += 50) {
      float f[9];
      std::memcpy(f, rec + 12, sizeof f);
      for (int k = 0; k < 3; ++k) {
        Vec3 p{f[3 * k], f[3 * k + 1], f[3 * k + 2]};
        if (!finite(p))
          throw InputError(path + ": triangle " + std::to_string(first + t) + " (byte offset " +
                           std::to_string(84 + 50ull * (first + t)) + ") has a NaN or infinite coordinate");
        corner[3 * t + k] = Welder::canonical(p);
        hashes[3 * t + k] = welder.prefetch(corner[3 * t + k]);
      }
    }
    for (std::uint32_t t = 0; t < n; ++t)
      for (int k = 0; k < 3; ++k) soup.triangles[first + t][k] = welder.index_of(corner[3 * t + k], hashes[3 * t + k]);
  }
  info.format = StlFormat::Binary;
  info.raw_triangles = count;
  return soup;
}

class AsciiParser {
 public:
  AsciiParser(const std::string& path, std::string_view data) : path_(path), data_(data) {}

  TriangleSoup parse(StlReadInfo& info) {
    TriangleSoup soup;
    soup.files = {path_};
    soup.name = file_stem(path_);
    Welder welder(soup.points);
    std::string tok;
    bool any_block = false;
    while (next(tok)) {
      if (!keyword(tok, "solid")) fail("expected 'solid', found '" + tok + "'");
      any_block = true;
      std::string block = rest_of_line();
      if (block.empty()) block = soup.name + "_" + std::to_string(soup.patch_names.size());
      auto patch = static_cast<std::uint32_t>(soup.patch_names.size());
      soup.patch_names.push_back(block);
      soup.file_of_patch.push_back(0);
      while (true) {
        if (!next(tok)) fail("unexpected end of file inside solid '" + block + "' (missing 'endsolid')");
        if (keyword(tok, "endsolid")) {
          rest_of_line();
          break;
        }
        if (!keyword(tok, "facet")) fail("expected 'facet' or 'endsolid', found '" + tok + "'");
        expect("normal");
        for (int k = 0; k < 3; ++k) number();  // normals are recomputed, never trusted
        expect("outer");
        expect("loop");
        Tri tri;
        for (int k = 0; k < 3; ++k) {
          expect("vertex");
          std::size_t vline = line_;
          Vec3 p{number(), number(), number()};
          if (!finite(p)) fail_at(vline, "vertex has a NaN or infinite coordinate");
          tri[k] = welder.index_of(p);
        }
        expect("endloop");
        expect("endfacet");
        soup.triangles.push_back(tri);
        soup.patch.push_back(patch);
      }
    }
    if (!any_block) throw InputError(path_ + ": ASCII STL holds no 'solid' block");
    if (soup.triangles.empty()) throw InputError(path_ + ": ASCII STL holds zero triangles");
    info.format = StlFormat::Ascii;
    info.raw_triangles = soup.triangles.size();
    return soup;
  }

 private:
  [[noreturn]] void fail_at(std::size_t line, const std::string& what) {
    throw InputError(path_ + ":" + std::to_string(line) + ": " + what);
  }
  [[noreturn]] void fail(const std::string& what) { fail_at(line_, what); }

  void skip_space() {
    while (pos_ < data_.size() && std::isspace(static_cast<unsigned char>(data_[pos_]))) {
      if (data_[pos_] == '\n') ++line_;
      ++pos_;
    }
  }
  bool next(std::string& tok) {
    skip_space();
    if (pos_ >= data_.size()) return false;
    std::size_t b = pos_;
    while (pos_ < data_.size() && !std::isspace(static_cast<unsigned char>(data_[pos_]))) ++pos_;
    tok.assign(data_.data() + b, pos_ - b);
    return true;
  }
  std::string rest_of_line() {
    while (pos_ < data_.size() && (data_[pos_] == ' ' || data_[pos_] == '\t')) ++pos_;
    std::size_t b = pos_;
    while (pos_ < data_.size() && data_[pos_] != '\n' && data_[pos_] != '\r') ++pos_;
    std::size_t e = pos_;
    while (e > b && std::isspace(static_cast<unsigned char>(data_[e - 1]))) --e;
    return std::string(data_.substr(b, e - b));
  }
  static bool keyword(const std::string& tok, const char* word) {
    std::size_t n = std::strlen(word);
    if (tok.size() != n) return false;
    for (std::size_t i = 0; i < n; ++i)
      if (std::tolower(static_cast<unsigned char>(tok[i])) != word[i]) return false;
    return true;
  }
  void expect(const char* word) {
    std::string tok;
    if (!next(tok)) fail(std::string("unexpected end of file, expected '") + word + "'");
    if (!keyword(tok, word)) fail(std::string("expected '") + word + "', found '" + tok + "'");
  }
  double number() {
    std::string tok;
    if (!next(tok)) fail("unexpected end of file, expected a number");
    double v = 0;
    auto [end, ec] = std::from_chars(tok.data(), tok.data() + tok.size(), v);
    if (ec == std::errc::result_out_of_range) fail("number out of range: '" + tok + "'");
    if (ec != std::errc() || end != tok.data() + tok.size()) fail("not a number: '" + tok + "'");
    return v;
  }

  const std::string& path_;
  std::string_view data_;
  std::size_t pos_ = 0;
  std::size_t line_ = 1;
};

}  // namespace

Box3 TriangleSoup::bbox() const {
  Box3 b;
  for (const Tri& t : triangles)
    for (int k = 0; k < 3; ++k) b.add(points[t[k]]);
  return b;
}

TriangleSoup read_stl(const std::string& path, StlReadInfo* info_out) {
  FileBytes file(path);
  std::string_view data = file.view();
  if (data.empty()) throw InputError(path + ": empty file");
  StlReadInfo info;
  info.bytes = data.size();
  TriangleSoup soup;
  bool binary_size_matches = false;
  if (data.size() >= 84) {
    std::uint32_t count;
    std::memcpy(&count, data.data() + 80, 4);
    binary_size_matches = 84ull + 50ull * count == data.size();
  }
  if (looks_ascii(data) && !(binary_size_matches && data.find('\0') != std::string_view::npos))
    soup = AsciiParser(path, data).parse(info);
  else
    soup = parse_binary(path, data, info);
  if (info_out) *info_out = info;
  return soup;
}

void append_soup(TriangleSoup& into, const TriangleSoup& part) {
  auto file_base = static_cast<std::uint32_t>(into.files.size());
  auto patch_base = static_cast<std::uint32_t>(into.patch_names.size());
  into.files.insert(into.files.end(), part.files.begin(), part.files.end());
  into.patch_names.insert(into.patch_names.end(), part.patch_names.begin(), part.patch_names.end());
  for (auto f : part.file_of_patch) into.file_of_patch.push_back(file_base + f);
  Welder welder(into.points);
  std::vector<std::uint32_t> remap(part.points.size());
  for (std::size_t i = 0; i < part.points.size(); ++i) remap[i] = welder.index_of(part.points[i]);
  into.triangles.reserve(into.triangles.size() + part.triangles.size());
  for (std::size_t t = 0; t < part.triangles.size(); ++t) {
    const Tri& tri = part.triangles[t];
    into.triangles.push_back({remap[tri[0]], remap[tri[1]], remap[tri[2]]});
    into.patch.push_back(patch_base + part.patch[t]);
  }
}

std::vector<TriangleSoup> split_by_file(const TriangleSoup& soup,
                                        std::vector<std::vector<std::uint32_t>>* triangle_of) {
  const std::size_t nfiles = std::max<std::size_t>(1, soup.files.size());
  std::vector<TriangleSoup> parts(nfiles);
  std::vector<std::vector<std::uint32_t>> remap(nfiles);
  std::vector<std::vector<std::uint32_t>> patch_remap(nfiles);
  if (triangle_of) triangle_of->assign(nfiles, {});
  constexpr std::uint32_t kNone = ~0u;
  for (std::size_t f = 0; f < nfiles; ++f) {
    parts[f].name = soup.name;
    if (f < soup.files.size()) parts[f].files = {soup.files[f]};
  }
  for (std::size_t t = 0; t < soup.triangles.size(); ++t) {
    std::uint32_t patch = t < soup.patch.size() ? soup.patch[t] : 0;
    std::size_t f = patch < soup.file_of_patch.size() ? soup.file_of_patch[patch] : 0;
    if (f >= nfiles) f = 0;
    TriangleSoup& part = parts[f];
    auto& m = remap[f];
    if (m.empty()) m.assign(soup.points.size(), kNone);
    auto& pm = patch_remap[f];
    if (pm.empty()) pm.assign(std::max<std::size_t>(1, soup.patch_names.size()), kNone);
    if (pm[patch] == kNone) {
      pm[patch] = static_cast<std::uint32_t>(part.patch_names.size());
      part.patch_names.push_back(patch < soup.patch_names.size() ? soup.patch_names[patch] : soup.name);
      part.file_of_patch.push_back(0);
    }
    Tri tri;
    for (int c = 0; c < 3; ++c) {
      std::uint32_t v = soup.triangles[t][c];
      if (m[v] == kNone) {
        m[v] = static_cast<std::uint32_t>(part.points.size());
        part.points.push_back(soup.points[v]);
      }
      tri[c] = m[v];
    }
    part.triangles.push_back(tri);
    part.patch.push_back(pm[patch]);
    if (triangle_of) (*triangle_of)[f].push_back(static_cast<std::uint32_t>(t));
  }
  std::erase_if(parts, [](const TriangleSoup& p) { return p.triangles.empty(); });
  return parts;
}

void weld_into(TriangleSoup& soup, const std::vector<Vec3>& corners) {
  Welder welder(soup.points);
  welder.reserve(soup.points.size() + corners.size() / 2 + 16);
  if (soup.patch_names.empty()) {
    soup.patch_names.push_back(soup.name.empty() ? "solid" : soup.name);
    soup.file_of_patch.push_back(0);
  }
  for (std::size_t i = 0; i + 2 < corners.size(); i += 3) {
    soup.triangles.push_back(
        {welder.index_of(corners[i]), welder.index_of(corners[i + 1]), welder.index_of(corners[i + 2])});
    soup.patch.push_back(0);
  }
}

void write_stl(const std::string& path, const TriangleSoup& soup, StlFormat format) {
  namespace fs = std::filesystem;
  fs::path target(path);
  fs::path tmp = target;
  tmp += ".tmp-hulk";
  {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) throw InputError(path + ": cannot open for writing");
    auto normal = [&](const Tri& t) {
      Vec3 n = cross(soup.points[t[1]] - soup.points[t[0]], soup.points[t[2]] - soup.points[t[0]]);
      double l = std::sqrt(dot(n, n));
      return l > 0 ? (1.0 / l) * n : Vec3{0, 0, 0};
    };
    if (format == StlFormat::Binary) {
      char header[80] = {};
      std::snprintf(header, sizeof header, "binary STL written by hulk-robust: %s", soup.name.c_str());
      out.write(header, 80);
      auto count = static_cast<std::uint32_t>(soup.triangles.size());
      out.write(reinterpret_cast<const char*>(&count), 4);
      std::string buf;
      buf.reserve(50 * 4096);
      for (const Tri& t : soup.triangles) {
        Vec3 n = normal(t);
        float f[12] = {float(n.x), float(n.y), float(n.z)};
        for (int k = 0; k < 3; ++k)
          for (int c = 0; c < 3; ++c) f[3 + 3 * k + c] = static_cast<float>(soup.points[t[k]][c]);
        buf.append(reinterpret_cast<const char*>(f), sizeof f);
        buf.append(2, '\0');
        if (buf.size() >= 50 * 4096) {
          out.write(buf.data(), static_cast<std::streamsize>(buf.size()));
          buf.clear();
        }
      }
      out.write(buf.data(), static_cast<std::streamsize>(buf.size()));
    } else {
      std::string name = soup.name.empty() ? "solid" : soup.name;
      out << "solid " << name << "\n";
      char line[256];
      for (const Tri& t : soup.triangles) {
        Vec3 n = normal(t);
        std::snprintf(line, sizeof line, "  facet normal %.9g %.9g %.9g\n    outer loop\n", n.x, n.y, n.z);
        out << line;
        for (int k = 0; k < 3; ++k) {
          Vec3 p = soup.points[t[k]];
          std::snprintf(line, sizeof line, "      vertex %.17g %.17g %.17g\n", p.x, p.y, p.z);
          out << line;
        }
        out << "    endloop\n  endfacet\n";
      }
      out << "endsolid " << name << "\n";
    }
    out.flush();
    if (!out) {
      out.close();
      fs::remove(tmp);
      throw InputError(path + ": write failed");
    }
  }
  fs::rename(tmp, target);
}

}  // namespace hulk
