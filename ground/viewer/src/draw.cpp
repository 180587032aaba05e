#include "ama/viewer/draw.hpp"

#include <cairo-svg.h>
#include <cairo.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <set>
#include <string>

namespace ama::viewer {
namespace {

struct Rgb {
  double r, g, b;
};

Rgb rgb(const std::vector<std::uint8_t>& bgr) { return {bgr[2] / 255.0, bgr[1] / 255.0, bgr[0] / 255.0}; }
Rgb colour(PathSegment s) { return rgb(segment_colour(s)); }

constexpr Rgb kBlack{0, 0, 0}, kText{0.15, 0.15, 0.15}, kGrid{0.72, 0.72, 0.72}, kBlocked{0.42, 0.42, 0.45};
constexpr Rgb kNoFlyOld{0.96, 0.55, 0.65}, kNoFlyNew{0.62, 0.45, 0.85}, kTransition{0.95, 0.6, 0.1},
    kRegion{0.45, 0.45, 0.45}, kBattery{0.55, 0.2, 0.6};

Rgb zone_colour(ZoneKind k) {
  switch (k) {
    case ZoneKind::goal_old:
      return colour(PathSegment::old_mission);
    case ZoneKind::goal_new:
      return colour(PathSegment::new_mission);
    case ZoneKind::no_fly_old:
      return kNoFlyOld;
    case ZoneKind::no_fly_new:
      return kNoFlyNew;
    case ZoneKind::transition:
      return kTransition;
    case ZoneKind::post:
      return kBlack;
    case ZoneKind::region:
      return kRegion;
  }
  return kRegion;
}

class Pen {
 public:
  explicit Pen(cairo_t* cr) : cr_(cr) {}
  cairo_t* cr() const { return cr_; }
  void set(Rgb c, double alpha = 1.0) const { cairo_set_source_rgba(cr_, c.r, c.g, c.b, alpha); }
  void line(double x0, double y0, double x1, double y1, Rgb c, double width, double alpha = 1.0) const {
    set(c, alpha);
    cairo_set_line_width(cr_, width);
    cairo_move_to(cr_, x0, y0);
    cairo_line_to(cr_, x1, y1);
    cairo_stroke(cr_);
  }
  void rect(double x, double y, double w, double h, Rgb c, double alpha = 1.0) const {
    set(c, alpha);
    cairo_rectangle(cr_, x, y, w, h);
    cairo_fill(cr_);
  }
  void frame(double x, double y, double w, double h, Rgb c, double width) const {
    set(c);
    cairo_set_line_width(cr_, width);
    cairo_rectangle(cr_, x, y, w, h);
    cairo_stroke(cr_);
  }
  /// Text with its baseline's left end at (x, y); `anchor` 0 left, 0.5 centred, 1 right.
  double text(const std::string& s, double x, double y, double size, Rgb c, bool bold = false,
              double anchor = 0.0) const {
    cairo_select_font_face(cr_, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL,
                           bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cr_, size);
    cairo_text_extents_t e;
    cairo_text_extents(cr_, s.c_str(), &e);
    set(c);
    cairo_move_to(cr_, x - anchor * e.x_advance, y);
    cairo_show_text(cr_, s.c_str());
    return e.x_advance;
  }
  /// Text on a white halo (readable over the grid and the path).
  void label(const std::string& s, double x, double y, double size, Rgb c, bool bold = false) const {
    cairo_select_font_face(cr_, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL,
                           bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cr_, size);
    cairo_move_to(cr_, x, y);
    cairo_text_path(cr_, s.c_str());
    cairo_set_source_rgba(cr_, 1, 1, 1, 0.85);
    cairo_set_line_width(cr_, 3.0);
    cairo_stroke(cr_);
    text(s, x, y, size, c, bold);
  }

 private:
  cairo_t* cr_;
};

/// The shape of an update marker ("hot-swap", or "uav2 hot-swap" in a fleet's picture); "" for an
/// action mark.
std::string marker_shape(const std::string& full) {
  const auto space = full.rfind(' ');
  const std::string label = space == std::string::npos ? full : full.substr(space + 1);
  if (label == "hot-swap") return "diamond";
  if (label == "stopOldSpec") return "square";
  if (label == "reconfigure") return "triangle";
  if (label == "startNewSpec") return "circle";
  if (label == "fallback") return "cross";
  return "";
}

void shape(const Pen& pen, const std::string& kind, double x, double y, double r, Rgb fill) {
  cairo_t* cr = pen.cr();
  cairo_new_path(cr);
  if (kind == "diamond") {
    cairo_move_to(cr, x, y - r);
    cairo_line_to(cr, x + r, y);
    cairo_line_to(cr, x, y + r);
    cairo_line_to(cr, x - r, y);
    cairo_close_path(cr);
  } else if (kind == "square") {
    cairo_rectangle(cr, x - 0.8 * r, y - 0.8 * r, 1.6 * r, 1.6 * r);
  } else if (kind == "triangle") {
    cairo_move_to(cr, x, y - r);
    cairo_line_to(cr, x + r, y + 0.8 * r);
    cairo_line_to(cr, x - r, y + 0.8 * r);
    cairo_close_path(cr);
  } else if (kind == "circle") {
    cairo_arc(cr, x, y, 0.85 * r, 0, 2 * M_PI);
  } else if (kind == "cross") {
    pen.line(x - r, y - r, x + r, y + r, fill, 3.0);
    pen.line(x - r, y + r, x + r, y - r, fill, 3.0);
    return;
  } else if (kind == "star") {
    for (int i = 0; i < 10; ++i) {
      const double a = -M_PI / 2 + i * M_PI / 5, rr = i % 2 == 0 ? r : 0.45 * r;
      if (i == 0)
        cairo_move_to(cr, x + rr * std::cos(a), y + rr * std::sin(a));
      else
        cairo_line_to(cr, x + rr * std::cos(a), y + rr * std::sin(a));
    }
    cairo_close_path(cr);
  }
  pen.set(fill);
  cairo_fill_preserve(cr);
  pen.set(kBlack);
  cairo_set_line_width(cr, 1.2);
  cairo_stroke(cr);
}

std::string seconds(double t) {
  char b[32];
  std::snprintf(b, sizeof b, t >= 100 ? "%.0f s" : "%.1f s", t);
  return b;
}

/// A round step (1, 2, 5 x 10^k) giving at most `most` intervals over `span`.
double nice_step(double span, int most) {
  if (!(span > 0)) return 1.0;
  const double raw = span / most, p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * p >= raw) return m * p;
  return 10.0 * p;
}

struct Drawing {
  const TrajectoryPlot& plot;
  const PictureFrame f;
  const Pen pen;

  [[nodiscard]] std::uint32_t cells() const { return plot.grid.columns * plot.grid.rows; }
  /// The cell's rectangle in pixels: left, top, width, height.
  [[nodiscard]] std::array<double, 4> cell_box(std::uint32_t c) const {
    const auto& g = plot.grid;
    const double x0 = g.origin_x + (c % g.columns) * g.cell_size, y0 = g.origin_y + (c / g.columns) * g.cell_size;
    const auto [l, t] = f.point(x0, y0 + g.cell_size);
    return {l, t, g.cell_size * f.scale, g.cell_size * f.scale};
  }
  [[nodiscard]] double cell_px() const { return plot.grid.cell_size * f.scale; }

  void hatch(std::uint32_t c, Rgb col, int direction) const {
    if (c >= cells()) return;
    const auto [l, t, w, h] = cell_box(c);
    cairo_t* cr = pen.cr();
    cairo_save(cr);
    cairo_rectangle(cr, l, t, w, h);
    cairo_clip(cr);
    pen.rect(l, t, w, h, col, 0.12);
    const double step = std::max(4.0, std::min(9.0, w / 3));
    for (double k = -h; k < w + h; k += step) {
      if (direction > 0) pen.line(l + k, t + h, l + k + h, t, col, 1.4);
      if (direction < 0) pen.line(l + k, t, l + k + h, t + h, col, 1.4);
      if (direction == 0) pen.line(l + k, t, l + k, t + h, col, 1.4);
    }
    cairo_restore(cr);
  }

  /// The edges of a set of cells that border a cell outside it.
  void outline(const std::vector<std::uint32_t>& cs, Rgb col, double width, bool dashed) const {
    const std::set<std::uint32_t> in(cs.begin(), cs.end());
    const auto& g = plot.grid;
    cairo_t* cr = pen.cr();
    if (dashed) {
      const double d[] = {5.0, 3.0};
      cairo_set_dash(cr, d, 2, 0);
    }
    for (auto c : cs) {
      if (c >= cells()) continue;
      const auto [l, t, w, h] = cell_box(c);
      const std::uint32_t col_i = c % g.columns, row = c / g.columns;
      if (col_i == 0 || !in.count(c - 1)) pen.line(l, t, l, t + h, col, width);
      if (col_i + 1 == g.columns || !in.count(c + 1)) pen.line(l + w, t, l + w, t + h, col, width);
      if (row == 0 || !in.count(c - g.columns)) pen.line(l, t + h, l + w, t + h, col, width);
      if (row + 1 == g.rows || !in.count(c + g.columns)) pen.line(l, t, l + w, t, col, width);
    }
    cairo_set_dash(cr, nullptr, 0, 0);
  }

  void grid() const {
    const auto& g = plot.grid;
    const bool numbered = cell_px() >= 26.0;
    for (auto c : plot.blocked)
      if (c < cells()) {
        const auto [l, t, w, h] = cell_box(c);
        pen.rect(l, t, w, h, kBlocked, 0.85);
      }
    // Grid lines.
    const auto [gl, gt] = f.point(g.origin_x, g.origin_y + g.rows * g.cell_size);
    const double gw = g.columns * cell_px(), gh = g.rows * cell_px();
    const double thin = cell_px() < 12 ? 0.4 : 0.8;
    for (std::uint32_t k = 0; k <= g.columns; ++k)
      pen.line(gl + k * cell_px(), gt, gl + k * cell_px(), gt + gh, kGrid, thin);
    for (std::uint32_t k = 0; k <= g.rows; ++k)
      pen.line(gl, gt + k * cell_px(), gl + gw, gt + k * cell_px(), kGrid, thin);
    if (numbered) {
      const double size = std::min(11.0, cell_px() / 3.2);
      for (std::uint32_t c = 0; c < cells(); ++c) {
        const auto [l, t, w, h] = cell_box(c);
        pen.text(std::to_string(c), l + 3, t + size + 2, size, {0.5, 0.5, 0.5});
      }
      return;
    }
    // Too small to number each cell: columns along the bottom, rows along the left, every k.
    const auto every = static_cast<std::uint32_t>(std::max(1.0, std::ceil(30.0 / cell_px())));
    const std::uint32_t k = every <= 2 ? every : (every <= 5 ? 5 : (every <= 10 ? 10 : 20));
    for (std::uint32_t c = 0; c < g.columns; c += k)
      pen.text(std::to_string(c), gl + (c + 0.5) * cell_px(), gt + gh + 12, 9, {0.4, 0.4, 0.4}, false, 0.5);
    for (std::uint32_t r = 0; r < g.rows; r += k)
      pen.text(std::to_string(r), gl - 4, gt + gh - (r + 0.5) * cell_px() + 3, 9, {0.4, 0.4, 0.4}, false, 1.0);
  }

  void zones() const {
    for (auto c : plot.no_fly_old) hatch(c, kNoFlyOld, 1);
    for (auto c : plot.no_fly_new) hatch(c, kNoFlyNew, -1);
    for (const auto& z : plot.zones) {
      const Rgb col = zone_colour(z.kind);
      switch (z.kind) {
        case ZoneKind::goal_old:
        case ZoneKind::goal_new:
          for (auto c : z.cells)
            if (c < cells()) {
              const auto [l, t, w, h] = cell_box(c);
              pen.rect(l, t, w, h, col, 0.13);
            }
          outline(z.cells, col, 2.0, false);
          break;
        case ZoneKind::no_fly_old:
          for (auto c : z.cells) hatch(c, col, 1);
          outline(z.cells, col, 1.5, false);
          break;
        case ZoneKind::no_fly_new:
          for (auto c : z.cells) hatch(c, col, -1);
          outline(z.cells, col, 1.5, false);
          break;
        case ZoneKind::transition:
          for (auto c : z.cells) hatch(c, col, 0);
          outline(z.cells, col, 1.5, true);
          break;
        case ZoneKind::region:
          outline(z.cells, col, 1.2, true);
          break;
        case ZoneKind::post:
          break;
      }
    }
    // Names last, over every zone: at the zone's first cell (posts: a star at the cell's centre).
    for (const auto& z : plot.zones) {
      if (z.cells.empty() || z.name.empty() || z.cells.front() >= cells()) continue;
      const auto [l, t, w, h] = cell_box(*std::min_element(z.cells.begin(), z.cells.end()));
      if (z.kind == ZoneKind::post) {
        const auto [pl, pt, pw, ph] = cell_box(z.cells.front());
        shape(pen, "star", pl + pw / 2, pt + ph / 2, 9, {1.0, 0.85, 0.1});
        pen.label(z.name, pl + pw / 2 + 10, pt + ph / 2 - 8, 12, kBlack, true);
        continue;
      }
      pen.label(z.name, l + 2, t + h - 3, 12, zone_colour(z.kind), true);
    }
  }

  void path() const {
    const auto& p = plot.path;
    cairo_t* cr = pen.cr();
    cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
    cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
    auto at = [&](const PathSample& s) {
      const auto [x, y] = f.point(s.x, s.y);
      const double d = segment_offset(s.segment);
      return std::pair{x + d, y + d};
    };
    // One stroke per run of a segment, in time order (later runs over earlier ones); a break
    // (another vehicle's path) starts a new stroke.
    for (std::size_t i = 1; i < p.size();) {
      if (p[i].break_before) {
        ++i;
        continue;
      }
      const PathSegment seg = p[i].segment;
      const auto [x0, y0] = at(PathSample{p[i - 1].x, p[i - 1].y, seg});
      cairo_move_to(cr, x0, y0);
      for (; i < p.size() && p[i].segment == seg && !p[i].break_before; ++i) {
        const auto [x, y] = at(p[i]);
        cairo_line_to(cr, x, y);
      }
      pen.set(colour(seg));
      cairo_set_line_width(cr, 3.0);
      cairo_stroke(cr);
    }
    // Arrows along the path, every ~90 pixels flown, pointing the way it went.
    double run = 0;
    for (std::size_t i = 1; i < p.size(); ++i) {
      if (p[i].break_before) continue;
      const auto [ax, ay] = at(p[i - 1]);
      const auto [bx, by] = at(p[i]);
      const double len = std::hypot(bx - ax, by - ay);
      run += len;
      if (run < 90.0 || len < 1e-6) continue;
      run = 0;
      const double ux = (bx - ax) / len, uy = (by - ay) / len;
      cairo_move_to(cr, bx + 6 * ux, by + 6 * uy);
      cairo_line_to(cr, bx - 5 * ux + 5 * uy, by - 5 * uy - 5 * ux);
      cairo_line_to(cr, bx - 5 * ux - 5 * uy, by - 5 * uy + 5 * ux);
      cairo_close_path(cr);
      pen.set(colour(p[i].segment));
      cairo_fill(cr);
    }
    // Time ticks: a dot and the time, at most a dozen.
    if (!p.empty() && !std::isnan(p.front().time) && !std::isnan(p.back().time)) {
      const double step = nice_step(p.back().time - p.front().time, 12);
      double next = std::ceil(p.front().time / step) * step;
      for (const auto& s : p) {
        if (std::isnan(s.time) || s.time < next) continue;
        const auto [x, y] = at(s);
        cairo_new_path(cr);
        cairo_arc(cr, x, y, 2.6, 0, 2 * M_PI);
        pen.set(kBlack);
        cairo_fill(cr);
        pen.label(seconds(s.time), x + 5, y - 5, 9, kText);
        next += step;
      }
    }
    if (!p.empty()) {
      const auto [sx, sy] = f.point(p.front().x, p.front().y);
      cairo_new_path(cr);
      cairo_arc(cr, sx, sy, 6, 0, 2 * M_PI);
      pen.set(kBlack);
      cairo_set_line_width(cr, 2);
      cairo_stroke(cr);
      const auto [ex, ey] = f.point(p.back().x, p.back().y);
      pen.line(ex - 7, ey, ex + 7, ey, kBlack, 2);
      pen.line(ex, ey - 7, ex, ey + 7, kBlack, 2);
    }
  }

  void marks() const {
    const auto& g = plot.grid;
    // Action marks: a square where each happened; per cell, one line per (label, segment) with a count.
    std::map<std::pair<std::int64_t, std::pair<std::string, int>>, int> counts;
    for (const auto& m : plot.marks) {
      if (!marker_shape(m.label).empty()) continue;
      const auto [x, y] = f.point(m.x, m.y);
      pen.rect(x - 4, y - 4, 8, 8, colour(m.segment));
      pen.frame(x - 4, y - 4, 8, 8, kBlack, 1);
      const double cx = std::floor((m.x - g.origin_x) / g.cell_size), cy = std::floor((m.y - g.origin_y) / g.cell_size);
      const bool inside = cx >= 0 && cy >= 0 && cx < g.columns && cy < g.rows;
      const std::int64_t cell = inside ? static_cast<std::int64_t>(cy) * g.columns + static_cast<std::int64_t>(cx) : -1;
      ++counts[{cell, {m.label, static_cast<int>(m.segment)}}];
    }
    std::map<std::int64_t, int> lines;
    for (const auto& [key, n] : counts) {
      if (key.first < 0) continue;
      const auto [l, t, w, h] = cell_box(static_cast<std::uint32_t>(key.first));
      const int line = lines[key.first]++;
      const std::string text = key.second.first + (n > 1 ? " x" + std::to_string(n) : std::string{});
      pen.label(text, l + 4, t + h - 6 - 14 * line, 11, colour(static_cast<PathSegment>(key.second.second)));
    }
    // The update's markers, with their time: those falling together (within 24 pixels) side by
    // side, their labels in a column to the right.
    std::vector<std::vector<const PlotMark*>> clusters;
    std::vector<std::pair<double, double>> anchors;
    for (const auto& m : plot.marks) {
      if (marker_shape(m.label).empty()) continue;
      const auto [x, y] = f.point(m.x, m.y);
      std::size_t k = 0;
      while (k < anchors.size() && std::hypot(anchors[k].first - x, anchors[k].second - y) > 24.0) ++k;
      if (k == anchors.size()) {
        anchors.emplace_back(x, y);
        clusters.emplace_back();
      }
      clusters[k].push_back(&m);
    }
    for (std::size_t k = 0; k < clusters.size(); ++k) {
      const auto [x, y] = anchors[k];
      const auto n = clusters[k].size();
      const double top = y - 14.0 - 14.0 * static_cast<double>(n - 1);
      for (std::size_t i = 0; i < n; ++i) {
        const PlotMark& m = *clusters[k][i];
        const double sx = x + 15.0 * static_cast<double>(i), sy = y - 14.0;
        const auto [mx, my] = f.point(m.x, m.y);
        pen.line(mx, my, sx, sy, kBlack, 0.8);
        const Rgb fill = marker_shape(m.label) == "cross" ? colour(PathSegment::fallback) : Rgb{1, 1, 1};
        shape(pen, marker_shape(m.label), sx, sy, 6.5, fill);
        const double lx = x + 15.0 * static_cast<double>(n) + 4, ly = top + 14.0 * static_cast<double>(i) + 4;
        shape(pen, marker_shape(m.label), lx + 4, ly - 4, 4.5, fill);
        pen.label(m.label + (std::isnan(m.time) ? "" : " " + seconds(m.time)), lx + 12, ly, 11, kBlack, true);
      }
    }
  }

  void header() const {
    pen.text(plot.title, 10, 22, 15, kBlack, true);
    double x = 10;
    const std::pair<const char*, PathSegment> legend[] = {{"old mission", PathSegment::old_mission},
                                                          {"update", PathSegment::update},
                                                          {"new mission", PathSegment::new_mission},
                                                          {"fallback", PathSegment::fallback}};
    for (const auto& [text, seg] : legend) {
      pen.line(x, 44, x + 26, 44, colour(seg), 3.5);
      x += 32 + pen.text(text, x + 32, 48, 12, kText) + 18;
    }
    x += 10;
    for (const auto& [text, kind] : {std::pair{"hot-swap", "diamond"}, std::pair{"stopOldSpec", "square"},
                                     std::pair{"reconfigure", "triangle"}, std::pair{"startNewSpec", "circle"}}) {
      shape(pen, kind, x + 6, 44, 6, {1, 1, 1});
      x += 16 + pen.text(text, x + 16, 48, 12, kText) + 14;
    }
    x = 10;
    auto swatch = [&](const char* text, Rgb c, int hatching) {
      if (hatching == 2) {
        pen.rect(x, 62, 22, 14, c, 0.85);
      } else if (hatching == 3) {
        pen.rect(x, 62, 22, 14, c, 0.15);
        pen.frame(x, 62, 22, 14, c, 2);
      } else {
        cairo_save(pen.cr());
        cairo_rectangle(pen.cr(), x, 62, 22, 14);
        cairo_clip(pen.cr());
        pen.rect(x, 62, 22, 14, c, 0.12);
        for (double k = -14; k < 36; k += 5) {
          if (hatching > 0) pen.line(x + k, 76, x + k + 14, 62, c, 1.4);
          if (hatching < 0) pen.line(x + k, 62, x + k + 14, 76, c, 1.4);
          if (hatching == 0) pen.line(x + k, 62, x + k, 76, c, 1.4);
        }
        cairo_restore(pen.cr());
      }
      x += 28 + pen.text(text, x + 28, 74, 12, kText) + 16;
    };
    swatch("old goals", colour(PathSegment::old_mission), 3);
    swatch("new goals", colour(PathSegment::new_mission), 3);
    swatch("no-fly old", kNoFlyOld, 1);
    swatch("no-fly new", kNoFlyNew, -1);
    swatch("transition zone", kTransition, 0);
    swatch("blocked", kBlocked, 2);
    if (cell_px() < 26.0)
      pen.text("cell = row x " + std::to_string(plot.grid.columns) + " + column", x + 8, 74, 12, {0.4, 0.4, 0.4});
    // Start and end of the path.
    pen.text("o start   + end   arrows: direction   dots: time", 10, 92, 11, {0.35, 0.35, 0.35});
  }

  void panel() const {
    if (f.panel_height <= 0) return;
    const auto& p = plot.path;
    double t0 = NAN, t1 = NAN, zmax = 1.0;
    bool battery = false;
    for (const auto& s : p) {
      if (std::isnan(s.time)) continue;
      t0 = std::isnan(t0) ? s.time : std::min(t0, s.time);
      t1 = std::isnan(t1) ? s.time : std::max(t1, s.time);
      if (!std::isnan(s.z)) zmax = std::max(zmax, s.z);
      battery = battery || !std::isnan(s.battery);
    }
    if (std::isnan(t0)) return;
    if (!(t1 > t0)) t1 = t0 + 1.0;
    const double left = 56, right = f.width - 56.0, top = f.panel_top + 18.0, bottom = f.panel_top + f.panel_height;
    auto tx = [&](double t) { return left + (t - t0) / (t1 - t0) * (right - left); };
    const double zstep = nice_step(zmax, 4), ztop = std::ceil(zmax / zstep) * zstep;
    auto zy = [&](double z) { return bottom - z / ztop * (bottom - top); };
    auto by = [&](double b) { return bottom - b / 100.0 * (bottom - top); };
    pen.text("height, battery and segment over time", left, f.panel_top + 10, 12, kBlack, true);
    // The segment flown, as bands.
    for (std::size_t i = 1; i < p.size(); ++i)
      if (!p[i].break_before && !std::isnan(p[i].time) && !std::isnan(p[i - 1].time))
        pen.rect(tx(p[i - 1].time), top, tx(p[i].time) - tx(p[i - 1].time) + 0.5, bottom - top, colour(p[i].segment),
                 0.13);
    pen.frame(left, top, right - left, bottom - top, kGrid, 1);
    for (double z = 0; z <= ztop + 1e-9; z += zstep) {
      pen.line(left - 4, zy(z), left, zy(z), kText, 1);
      pen.text(std::to_string(static_cast<int>(z)) + " m", left - 6, zy(z) + 4, 10, kText, false, 1.0);
    }
    const double tstep = nice_step(t1 - t0, 10);
    for (double t = std::ceil(t0 / tstep) * tstep; t <= t1 + 1e-9; t += tstep) {
      pen.line(tx(t), bottom, tx(t), bottom + 4, kText, 1);
      pen.text(seconds(t), tx(t), bottom + 16, 10, kText, false, 0.5);
    }
    auto series = [&](auto value, auto y_of, Rgb c, double width) {
      bool open = false;
      for (const auto& s : p) {
        const double v = value(s);
        if (s.break_before) open = false;
        if (std::isnan(s.time) || std::isnan(v)) {
          open = false;
          continue;
        }
        if (open)
          cairo_line_to(pen.cr(), tx(s.time), y_of(v));
        else
          cairo_move_to(pen.cr(), tx(s.time), y_of(v));
        open = true;
      }
      pen.set(c);
      cairo_set_line_width(pen.cr(), width);
      cairo_stroke(pen.cr());
    };
    series([](const PathSample& s) { return s.z; }, zy, kBlack, 1.8);
    pen.text("height", right - 150, top + 14, 11, kBlack, true);
    if (battery) {
      series([](const PathSample& s) { return s.battery; }, by, kBattery, 1.8);
      for (int b = 0; b <= 100; b += 25) {
        pen.line(right, by(b), right + 4, by(b), kBattery, 1);
        pen.text(std::to_string(b) + " %", right + 6, by(b) + 4, 10, kBattery);
      }
      pen.text("battery", right - 90, top + 14, 11, kBattery, true);
    }
    // The update's markers as vertical lines with their names.
    int k = 0;
    for (const auto& m : plot.marks) {
      const auto kind = marker_shape(m.label);
      if (kind.empty() || std::isnan(m.time)) continue;
      const double x = tx(m.time);
      const double d[] = {4.0, 3.0};
      cairo_set_dash(pen.cr(), d, 2, 0);
      pen.line(x, top, x, bottom, kText, 1);
      cairo_set_dash(pen.cr(), nullptr, 0, 0);
      shape(pen, kind, x, top + 10 + 14.0 * (k % 4), 5, kind == "cross" ? colour(PathSegment::fallback) : Rgb{1, 1, 1});
      pen.label(m.label, x + 8, top + 14 + 14.0 * (k % 4), 10, kBlack);
      ++k;
    }
  }

  void all() const {
    pen.rect(0, 0, f.width, f.height, {1, 1, 1});
    cairo_set_antialias(pen.cr(), CAIRO_ANTIALIAS_BEST);
    grid();
    zones();
    // Other workspaces' cells: dashed, their numbers in the lower right corner.
    for (const auto& oc : plot.other_cells) {
      const auto [l, t] = f.point(oc.x - 0.5 * oc.size, oc.y + 0.5 * oc.size);
      const double w = oc.size * f.scale;
      const double d[] = {5.0, 5.0};
      cairo_set_dash(pen.cr(), d, 2, 0);
      pen.frame(std::round(l) + 0.5, std::round(t) + 0.5, w, w, {150 / 255.0, 150 / 255.0, 150 / 255.0}, 1);
      cairo_set_dash(pen.cr(), nullptr, 0, 0);
      pen.text(std::to_string(oc.number), l + w - 4, t + w - 6, 11, {0.5, 0.5, 0.5}, false, 1.0);
    }
    path();
    marks();
    for (const auto& n : plot.names) {
      const auto [x, y] = f.point(n.x, n.y);
      pen.label(n.label, x + 8, y + 16, 13, colour(n.segment), true);
    }
    header();
    panel();
  }
};

using Surface = std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)>;
using Context = std::unique_ptr<cairo_t, decltype(&cairo_destroy)>;

void draw_on(cairo_surface_t* surface, const TrajectoryPlot& plot, const PictureFrame& f) {
  Context cr(cairo_create(surface), cairo_destroy);
  Drawing{plot, f, Pen(cr.get())}.all();
}

}  // namespace

std::vector<std::uint8_t> Image::at(int column, int row) const {
  const auto i =
      (static_cast<std::size_t>(row) * static_cast<std::size_t>(width) + static_cast<std::size_t>(column)) * 3;
  return {bgr.at(i), bgr.at(i + 1), bgr.at(i + 2)};
}

Image render_trajectory(const TrajectoryPlot& plot) {
  const PictureFrame f = picture_frame(plot);
  Surface surface(cairo_image_surface_create(CAIRO_FORMAT_RGB24, f.width, f.height), cairo_surface_destroy);
  draw_on(surface.get(), plot, f);
  cairo_surface_flush(surface.get());
  Image out;
  out.width = f.width;
  out.height = f.height;
  out.bgr.resize(static_cast<std::size_t>(f.width) * static_cast<std::size_t>(f.height) * 3);
  const unsigned char* data = cairo_image_surface_get_data(surface.get());
  const int stride = cairo_image_surface_get_stride(surface.get());
  for (int r = 0; r < f.height; ++r)
    for (int c = 0; c < f.width; ++c) {
      const unsigned char* px = data + static_cast<std::ptrdiff_t>(r) * stride + 4 * c;  // B, G, R, x (little endian)
      auto* o =
          &out.bgr[(static_cast<std::size_t>(r) * static_cast<std::size_t>(f.width) + static_cast<std::size_t>(c)) * 3];
      o[0] = px[0];
      o[1] = px[1];
      o[2] = px[2];
    }
  return out;
}

Result<bool> write_png(const Image& image, const std::filesystem::path& path) {
  if (image.width <= 0 || image.height <= 0) return Failure{"empty image"};
  Surface surface(cairo_image_surface_create(CAIRO_FORMAT_RGB24, image.width, image.height), cairo_surface_destroy);
  unsigned char* data = cairo_image_surface_get_data(surface.get());
  const int stride = cairo_image_surface_get_stride(surface.get());
  for (int r = 0; r < image.height; ++r)
    for (int c = 0; c < image.width; ++c) {
      const auto i =
          (static_cast<std::size_t>(r) * static_cast<std::size_t>(image.width) + static_cast<std::size_t>(c)) * 3;
      unsigned char* px = data + static_cast<std::ptrdiff_t>(r) * stride + 4 * c;
      px[0] = image.bgr[i];
      px[1] = image.bgr[i + 1];
      px[2] = image.bgr[i + 2];
      px[3] = 255;
    }
  cairo_surface_mark_dirty(surface.get());
  if (cairo_surface_write_to_png(surface.get(), path.string().c_str()) != CAIRO_STATUS_SUCCESS)
    return Failure{"cannot write " + path.string()};
  return true;
}

Result<bool> write_picture(const TrajectoryPlot& plot, const std::filesystem::path& path) {
  const PictureFrame f = picture_frame(plot);
  if (is_svg(path.string())) {
    Surface surface(cairo_svg_surface_create(path.string().c_str(), f.width, f.height), cairo_surface_destroy);
    if (cairo_surface_status(surface.get()) != CAIRO_STATUS_SUCCESS) return Failure{"cannot write " + path.string()};
    draw_on(surface.get(), plot, f);
    cairo_surface_finish(surface.get());
    if (cairo_surface_status(surface.get()) != CAIRO_STATUS_SUCCESS) return Failure{"cannot write " + path.string()};
    return true;
  }
  Surface surface(cairo_image_surface_create(CAIRO_FORMAT_RGB24, f.width, f.height), cairo_surface_destroy);
  draw_on(surface.get(), plot, f);
  if (cairo_surface_write_to_png(surface.get(), path.string().c_str()) != CAIRO_STATUS_SUCCESS)
    return Failure{"cannot write " + path.string()};
  return true;
}

}  // namespace ama::viewer
