#include "canvas.hpp"

#include <cairo-svg.h>
#include <cairo.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>

#include "hulk/io/writer.hpp"

namespace hulk::render::detail {
namespace {

cairo_status_t append_bytes(void* closure, const unsigned char* data, unsigned int n) {
  static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), n);
  return CAIRO_STATUS_SUCCESS;
}

void check(cairo_status_t s, const char* what) {
  if (s != CAIRO_STATUS_SUCCESS)
    throw std::runtime_error(std::string("cairo: ") + what + ": " + cairo_status_to_string(s));
}

}  // namespace

Canvas::Canvas(const ImageOptions& opts) : width_(opts.width), height_(opts.height), format_(opts.format) {
  if (format_ == ImageFormat::Svg) {
    surface_ = cairo_svg_surface_create_for_stream(append_bytes, &svg_bytes_, width_, height_);
  } else {
    surface_ = cairo_image_surface_create(CAIRO_FORMAT_RGB24, width_, height_);
  }
  check(cairo_surface_status(surface_), "creating the surface");
  cr_ = cairo_create(surface_);
  check(cairo_status(cr_), "creating the context");
  cairo_select_font_face(cr_, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  fill_rect(0, 0, width_, height_, {255, 255, 255});
}

Canvas::~Canvas() {
  if (cr_) cairo_destroy(cr_);
  if (surface_) cairo_surface_destroy(surface_);
}

void Canvas::set_colour(Rgb c) { cairo_set_source_rgb(cr_, c.r / 255.0, c.g / 255.0, c.b / 255.0); }

void Canvas::fill_rect(double x, double y, double w, double h, Rgb c) {
  cairo_save(cr_);
  cairo_set_antialias(cr_, CAIRO_ANTIALIAS_NONE);
  set_colour(c);
  cairo_rectangle(cr_, x, y, w, h);
  cairo_fill(cr_);
  cairo_restore(cr_);
}

void Canvas::stroke_rect(double x, double y, double w, double h, Rgb c, double line_width) {
  set_colour(c);
  cairo_set_line_width(cr_, line_width);
  cairo_rectangle(cr_, x, y, w, h);
  cairo_stroke(cr_);
}

void Canvas::line(double x0, double y0, double x1, double y1, Rgb c, double line_width, bool dashed) {
  polyline({{x0, y0}, {x1, y1}}, c, line_width, dashed);
}

void Canvas::polyline(const std::vector<Point2>& pts, Rgb c, double line_width, bool dashed) {
  if (pts.size() < 2) return;
  cairo_save(cr_);
  set_colour(c);
  cairo_set_line_width(cr_, line_width);
  cairo_set_line_join(cr_, CAIRO_LINE_JOIN_ROUND);
  if (dashed) {
    const double dash[] = {6.0, 4.0};
    cairo_set_dash(cr_, dash, 2, 0);
  }
  cairo_move_to(cr_, pts[0].x, pts[0].y);
  for (std::size_t i = 1; i < pts.size(); ++i) cairo_line_to(cr_, pts[i].x, pts[i].y);
  cairo_stroke(cr_);
  cairo_restore(cr_);
}

void Canvas::marker(double x, double y, Rgb c, double radius) {
  set_colour(c);
  cairo_arc(cr_, x, y, radius, 0, 2 * std::numbers::pi);
  cairo_fill(cr_);
}

double Canvas::text_width(const std::string& s, double size) {
  cairo_set_font_size(cr_, size);
  cairo_text_extents_t e;
  cairo_text_extents(cr_, s.c_str(), &e);
  return e.x_advance;
}

void Canvas::text(double x, double y, const std::string& s, double size, Align a, VAlign v, bool vertical, Rgb c) {
  cairo_save(cr_);
  set_colour(c);
  cairo_set_font_size(cr_, size);
  cairo_font_extents_t fe;
  cairo_font_extents(cr_, &fe);
  const double w = text_width(s, size);
  cairo_translate(cr_, x, y);
  if (vertical) cairo_rotate(cr_, -std::numbers::pi / 2);
  double dx = a == Align::Left ? 0 : (a == Align::Centre ? -w / 2 : -w);
  double dy = v == VAlign::Bottom ? 0 : (v == VAlign::Top ? fe.ascent : fe.ascent / 2 - fe.descent / 2);
  cairo_move_to(cr_, dx, dy);
  cairo_show_text(cr_, s.c_str());
  cairo_restore(cr_);
}

void Canvas::clip(double x, double y, double w, double h) {
  cairo_save(cr_);
  cairo_rectangle(cr_, x, y, w, h);
  cairo_clip(cr_);
}

void Canvas::unclip() { cairo_restore(cr_); }

void Canvas::save(const std::string& path) {
  std::string bytes;
  if (format_ == ImageFormat::Svg) {
    cairo_surface_finish(surface_);
    check(cairo_surface_status(surface_), "finishing the SVG");
    bytes = std::move(svg_bytes_);
  } else {
    cairo_surface_flush(surface_);
    check(cairo_surface_write_to_png_stream(surface_, append_bytes, &bytes), "encoding the PNG");
  }
  io::AtomicFile out(path);
  out.write(bytes);
  out.commit();
}

std::vector<double> nice_ticks(double lo, double hi, int max_ticks) {
  if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi)) return {lo};
  const double raw = (hi - lo) / std::max(1, max_ticks);
  const double pow10 = std::pow(10.0, std::floor(std::log10(raw)));
  double step = 10 * pow10;
  for (double m : {1.0, 2.0, 5.0})
    if (m * pow10 >= raw) {
      step = m * pow10;
      break;
    }
  std::vector<double> ticks;
  for (double k = std::ceil(lo / step - 1e-9); k * step <= hi + step * 1e-9; ++k) ticks.push_back(k == 0 ? 0.0 : k * step);
  return ticks;
}

std::vector<double> log_ticks(double lo, double hi) {
  std::vector<double> ticks;
  for (double t = std::pow(10.0, std::ceil(std::log10(lo) - 1e-9)); t <= hi * (1 + 1e-9); t *= 10) ticks.push_back(t);
  return ticks;
}

std::string tick_label(double v, double step) {
  char buf[64];
  if (std::abs(v) >= 1e6 || (v != 0 && std::abs(v) < 1e-4)) {
    std::snprintf(buf, sizeof buf, "%.3g", v);
    return buf;
  }
  int decimals = step >= 1 ? 0 : static_cast<int>(std::ceil(-std::log10(step) - 1e-9));
  std::snprintf(buf, sizeof buf, "%.*f", std::min(decimals, 6), v);
  return buf;
}

double nice_length(double limit) {
  if (!(limit > 0)) return 0;
  const double pow10 = std::pow(10.0, std::floor(std::log10(limit)));
  for (double m : {5.0, 2.0, 1.0})
    if (m * pow10 <= limit * (1 + 1e-12)) return m * pow10;
  return pow10;
}

}  // namespace hulk::render::detail
