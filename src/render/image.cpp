#include "hulk/render/image.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cstdio>

#include "hulk/common/error.hpp"

namespace hulk::render {

std::string size_text(const ImageOptions& opts) {
  return std::to_string(opts.width) + "x" + std::to_string(opts.height);
}

void parse_size(const std::string& text, ImageOptions& opts) {
  int w = 0, h = 0;
  char tail = 0;
  if (std::sscanf(text.c_str(), "%dx%d%c", &w, &h, &tail) != 2 || w < 64 || h < 64 || w > 16384 || h > 16384)
    throw InputError("image size '" + text + "': expected WxH, each between 64 and 16384");
  opts.width = w;
  opts.height = h;
}

ImageFormat format_from_name(const std::string& name) {
  if (name == "png") return ImageFormat::Png;
  if (name == "svg") return ImageFormat::Svg;
  throw InputError("image format '" + name + "': expected png or svg");
}

ImageFormat format_from_path(const std::string& path) {
  std::string ext = path.size() >= 4 ? path.substr(path.size() - 4) : "";
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ext == ".png") return ImageFormat::Png;
  if (ext == ".svg") return ImageFormat::Svg;
  throw InputError(path + ": unknown image extension (expected .png or .svg, or give --format)");
}

ImageFormat resolve_format(const std::string& path, const std::string& name) {
  return name.empty() ? format_from_path(path) : format_from_name(name);
}

std::string Rgb::hex() const {
  char buf[8];
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", r, g, b);
  return buf;
}

Rgb formation_colour(std::size_t n) {
  // Tableau 10 without its grey (kept for the background) plus four more distinct hues.
  static constexpr std::array<Rgb, 13> palette{{{31, 119, 180},
                                                {255, 127, 14},
                                                {44, 160, 44},
                                                {214, 39, 40},
                                                {148, 103, 189},
                                                {140, 86, 75},
                                                {227, 119, 194},
                                                {188, 189, 34},
                                                {23, 190, 207},
                                                {0, 0, 128},
                                                {128, 128, 0},
                                                {0, 128, 128},
                                                {128, 0, 0}}};
  Rgb c = palette[n % palette.size()];
  // Each further round is darker by a third, so colours stay distinct for ~40 formations.
  for (std::size_t round = n / palette.size(); round > 0; --round) {
    c.r = static_cast<std::uint8_t>(c.r * 2 / 3);
    c.g = static_cast<std::uint8_t>(c.g * 2 / 3);
    c.b = static_cast<std::uint8_t>(c.b * 2 / 3);
  }
  return c;
}

Rgb background_colour() { return {204, 204, 204}; }

std::map<int, Rgb> material_colours(const std::map<int, std::string>& names) {
  std::map<int, Rgb> colours;
  std::size_t n = 0;
  for (const auto& [id, name] : names) colours[id] = name == "background" ? background_colour() : formation_colour(n++);
  return colours;
}

}  // namespace hulk::render
