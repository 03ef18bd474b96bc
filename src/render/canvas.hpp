// A Cairo drawing surface for one PNG or SVG image, written atomically (temporary file +
// rename) on save(). Shapes are filled without antialiasing so that every pixel inside a
// shape has exactly its colour (tests sample them); lines and text are antialiased.
#pragma once
#include <string>
#include <vector>

#include "hulk/render/image.hpp"

typedef struct _cairo cairo_t;
typedef struct _cairo_surface cairo_surface_t;

namespace hulk::render::detail {

enum class Align { Left, Centre, Right };
enum class VAlign { Top, Middle, Bottom };

struct Point2 {
  double x = 0, y = 0;
};

class Canvas {
 public:
  explicit Canvas(const ImageOptions& opts);
  ~Canvas();
  Canvas(const Canvas&) = delete;
  Canvas& operator=(const Canvas&) = delete;

  int width() const { return width_; }
  int height() const { return height_; }

  void fill_rect(double x, double y, double w, double h, Rgb c);
  void stroke_rect(double x, double y, double w, double h, Rgb c, double line_width);
  void line(double x0, double y0, double x1, double y1, Rgb c, double line_width, bool dashed = false);
  // One path through all points (a curve of a plot).
  void polyline(const std::vector<Point2>& pts, Rgb c, double line_width, bool dashed = false);
  void marker(double x, double y, Rgb c, double radius);
  void text(double x, double y, const std::string& s, double size, Align a = Align::Left,
            VAlign v = VAlign::Bottom, bool vertical = false, Rgb c = {0, 0, 0});
  double text_width(const std::string& s, double size);
  // Restrict drawing to a rectangle until unclip().
  void clip(double x, double y, double w, double h);
  void unclip();

  // Writes the image to `path` (PNG or SVG as constructed); nothing appears there on failure.
  void save(const std::string& path);

 private:
  void set_colour(Rgb c);
  int width_, height_;
  ImageFormat format_;
  std::string svg_bytes_;
  cairo_surface_t* surface_ = nullptr;
  cairo_t* cr_ = nullptr;
};

// About `max_ticks` round tick positions (1, 2 or 5 times a power of ten) within [lo, hi].
std::vector<double> nice_ticks(double lo, double hi, int max_ticks);
// Powers of ten within [lo, hi] (lo > 0), for a logarithmic axis.
std::vector<double> log_ticks(double lo, double hi);
// A tick label with as many decimals as the step needs ("1500", "0.25", "1e+06").
std::string tick_label(double v, double step);
// A round length (1, 2 or 5 times a power of ten) at most `limit`.
double nice_length(double limit);

}  // namespace hulk::render::detail
