// Image settings shared by the slice renderer and the report plots: size, PNG or SVG, and the
// material colours (one palette for both, so a formation has the same colour everywhere).
#pragma once
#include <cstdint>
#include <map>
#include <string>

namespace hulk::render {

enum class ImageFormat { Png, Svg };

struct ImageOptions {
  int width = 1200, height = 900;  // pixels (PNG) or points (SVG)
  ImageFormat format = ImageFormat::Png;
};

// "WxH" with 64 <= W, H <= 16384; throws InputError otherwise.
void parse_size(const std::string& text, ImageOptions& opts);
// "WxH", as parse_size reads it.
std::string size_text(const ImageOptions& opts);
// "png" or "svg"; throws InputError otherwise.
ImageFormat format_from_name(const std::string& name);
// From the extension (.png, .svg, case-insensitive); throws InputError for any other.
ImageFormat format_from_path(const std::string& path);
// Explicit name when given, else from the path.
ImageFormat resolve_format(const std::string& path, const std::string& name);

struct Rgb {
  std::uint8_t r = 0, g = 0, b = 0;
  std::string hex() const;  // "#rrggbb"
  bool operator==(const Rgb&) const = default;
};

// Colour of the n-th formation in legend order (0-based): a qualitative palette of clearly
// distinct colours, repeated with darker shades past its end.
Rgb formation_colour(std::size_t n);
// Colour of the background material (cells in no solid).
Rgb background_colour();
// Colour per material id: the one named "background" (as the mesher names it) grey, the
// others in id order from formation_colour. The mesh and the plots of one run agree.
std::map<int, Rgb> material_colours(const std::map<int, std::string>& names);

}  // namespace hulk::render
