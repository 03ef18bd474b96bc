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
#include <memory>
#include <string_view>

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include "hulk/common/atomic_file.hpp"
#include "hulk/common/error.hpp"
#include "soup/welder.hpp"

namespace hulk {
namespace {

using detail::Welder;

// The whole file, memory-mapped (no copy) when it is a regular file.
class FileBytes {
 public:
  explicit FileBytes(const std::string& path) {
    int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);  // a FIFO must not block open()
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
  Welder welder(soup.points, count / 2 + 16);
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

void write_stl(const std::string& path, const TriangleSoup& soup, StlFormat format) {
  AtomicFile out(path);
  auto normal = [&](const Tri& t) {
    Vec3 n = cross(soup.points[t[1]] - soup.points[t[0]], soup.points[t[2]] - soup.points[t[0]]);
    double l = std::sqrt(dot(n, n));
    return l > 0 ? (1.0 / l) * n : Vec3{0, 0, 0};
  };
  if (format == StlFormat::Binary) {
    if (soup.triangles.size() > 0xffffffffu)
      throw OutputError(path + ": " + std::to_string(soup.triangles.size()) +
                        " triangles do not fit the 32-bit count of binary STL (use --ascii)");
    char header[80] = {};
    std::snprintf(header, sizeof header, "binary STL written by hulk-robust: %s", soup.name.c_str());
    out.write(header, 80);
    auto count = static_cast<std::uint32_t>(soup.triangles.size());
    out.write(&count, 4);
    for (const Tri& t : soup.triangles) {
      Vec3 n = normal(t);
      float f[12] = {float(n.x), float(n.y), float(n.z)};
      for (int k = 0; k < 3; ++k)
        for (int c = 0; c < 3; ++c) f[3 + 3 * k + c] = static_cast<float>(soup.points[t[k]][c]);
      out.write(f, sizeof f);
      out.write(std::string_view("\0\0", 2));
    }
  } else {
    std::string name = soup.name.empty() ? "solid" : soup.name;
    out.write("solid " + name + "\n");
    char line[256];
    for (const Tri& t : soup.triangles) {
      Vec3 n = normal(t);
      int len = std::snprintf(line, sizeof line, "  facet normal %.9g %.9g %.9g\n    outer loop\n", n.x, n.y, n.z);
      out.write(line, static_cast<std::size_t>(len));
      for (int k = 0; k < 3; ++k) {
        Vec3 p = soup.points[t[k]];
        len = std::snprintf(line, sizeof line, "      vertex %.17g %.17g %.17g\n", p.x, p.y, p.z);
        out.write(line, static_cast<std::size_t>(len));
      }
      out.write(std::string_view("    endloop\n  endfacet\n"));
    }
    out.write("endsolid " + name + "\n");
  }
  out.commit();
}

}  // namespace hulk
