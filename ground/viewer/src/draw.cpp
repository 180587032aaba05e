#include "ama/viewer/draw.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace ama::viewer {
namespace {

cv::Point to_px(const PictureFrame& f, double x, double y) {
  const auto [column, row] = f.pixel(x, y);
  return {column, row};
}

cv::Scalar colour(PathSegment s) {
  const auto c = segment_colour(s);
  return {static_cast<double>(c[0]), static_cast<double>(c[1]), static_cast<double>(c[2])};
}

}  // namespace

std::vector<std::uint8_t> Image::at(int column, int row) const {
  const auto i =
      (static_cast<std::size_t>(row) * static_cast<std::size_t>(width) + static_cast<std::size_t>(column)) * 3;
  return {bgr.at(i), bgr.at(i + 1), bgr.at(i + 2)};
}

Image render_trajectory(const TrajectoryPlot& plot) {
  const PictureFrame f = picture_frame(plot);
  cv::Mat img(f.height, f.width, CV_8UC3, cv::Scalar(255, 255, 255));
  const auto& g = plot.grid;
  auto cell_rect = [&](std::uint32_t cell) {
    const double x0 = g.origin_x + (cell % g.columns) * g.cell_size;
    const double y0 = g.origin_y + (cell / g.columns) * g.cell_size;
    return std::pair{to_px(f, x0, y0 + g.cell_size), to_px(f, x0 + g.cell_size, y0)};
  };
  // No-fly cells: old mission hatched one way in pink, new mission the other way in violet.
  auto hatch = [&](std::uint32_t cell, const cv::Scalar& c, bool rising) {
    if (cell >= g.columns * g.rows) return;
    const auto [tl, br] = cell_rect(cell);
    cv::Mat roi = img(cv::Rect(tl, br));
    const int w = roi.cols, h = roi.rows;
    for (int k = -h; k < w + h; k += 8) {
      if (rising)
        cv::line(roi, {k, h}, {k + h, 0}, c, 2, cv::LINE_AA);
      else
        cv::line(roi, {k, 0}, {k + h, h}, c, 2, cv::LINE_AA);
    }
  };
  for (auto c : plot.no_fly_old) hatch(c, {180, 160, 250}, true);
  for (auto c : plot.no_fly_new) hatch(c, {220, 150, 200}, false);
  for (std::uint32_t cell = 0; cell < g.columns * g.rows; ++cell) {
    const auto [tl, br] = cell_rect(cell);
    cv::rectangle(img, tl, br, {120, 120, 120}, 1);
    cv::putText(img, std::to_string(cell), tl + cv::Point(6, 22), cv::FONT_HERSHEY_SIMPLEX, 0.6, {90, 90, 90}, 1,
                cv::LINE_AA);
  }
  // Other workspaces' cells: dashed, their numbers in the lower right corner.
  for (const auto& oc : plot.other_cells) {
    const cv::Point tl = to_px(f, oc.x - 0.5 * oc.size, oc.y + 0.5 * oc.size);
    const cv::Point br = to_px(f, oc.x + 0.5 * oc.size, oc.y - 0.5 * oc.size);
    const cv::Scalar grey(150, 150, 150);
    const auto dashed = [&](cv::Point a, cv::Point b) {
      const double length = std::hypot(b.x - a.x, b.y - a.y);
      for (double t = 0; t < length; t += 10.0) {
        const double u = std::min(length, t + 5.0);
        cv::line(img, a + (b - a) * (t / length), a + (b - a) * (u / length), grey, 1);
      }
    };
    dashed(tl, {br.x, tl.y});
    dashed({br.x, tl.y}, br);
    dashed(br, {tl.x, br.y});
    dashed({tl.x, br.y}, tl);
    cv::putText(img, std::to_string(oc.number), br - cv::Point(22, 6), cv::FONT_HERSHEY_SIMPLEX, 0.45, grey, 1,
                cv::LINE_AA);
  }
  for (std::size_t i = 1; i < plot.path.size(); ++i) {
    const auto& a = plot.path[i - 1];
    const auto& b = plot.path[i];
    cv::line(img, to_px(f, a.x, a.y), to_px(f, b.x, b.y), colour(b.segment), 3, cv::LINE_AA);
  }
  // Marks: a square where each happened; per cell, one line per (label, segment) with a count.
  std::map<std::pair<std::int64_t, std::pair<std::string, int>>, int> counts;  // (cell, (label, segment)) -> n
  for (const auto& m : plot.marks) {
    const auto p = to_px(f, m.x, m.y);
    cv::rectangle(img, p - cv::Point(4, 4), p + cv::Point(4, 4), colour(m.segment), cv::FILLED);
    cv::rectangle(img, p - cv::Point(4, 4), p + cv::Point(4, 4), {0, 0, 0}, 1);
    const double cx = std::floor((m.x - g.origin_x) / g.cell_size);
    const double cy = std::floor((m.y - g.origin_y) / g.cell_size);
    const bool inside = cx >= 0 && cy >= 0 && cx < g.columns && cy < g.rows;
    const std::int64_t cell = inside ? static_cast<std::int64_t>(cy) * g.columns + static_cast<std::int64_t>(cx) : -1;
    ++counts[{cell, {m.label, static_cast<int>(m.segment)}}];
  }
  std::map<std::int64_t, int> lines;
  for (const auto& [key, n] : counts) {
    const auto cell = key.first;
    if (cell < 0) continue;
    const auto [tl, br] = cell_rect(static_cast<std::uint32_t>(cell));
    const int line = lines[cell]++;
    const std::string text = key.second.first + (n > 1 ? " x" + std::to_string(n) : std::string{});
    cv::putText(img, text, {tl.x + 6, br.y - 8 - 16 * line}, cv::FONT_HERSHEY_SIMPLEX, 0.42,
                colour(static_cast<PathSegment>(key.second.second)), 1, cv::LINE_AA);
  }
  if (!plot.path.empty()) {
    cv::circle(img, to_px(f, plot.path.front().x, plot.path.front().y), 6, {0, 0, 0}, 2, cv::LINE_AA);
    cv::drawMarker(img, to_px(f, plot.path.back().x, plot.path.back().y), {0, 0, 0}, cv::MARKER_CROSS, 14, 2);
  }
  // Title and legend along the top.
  cv::putText(img, plot.title, {10, 22}, cv::FONT_HERSHEY_SIMPLEX, 0.6, {0, 0, 0}, 1, cv::LINE_AA);
  const std::pair<const char*, PathSegment> legend[] = {{"old mission", PathSegment::old_mission},
                                                        {"update", PathSegment::update},
                                                        {"new mission", PathSegment::new_mission},
                                                        {"fallback", PathSegment::fallback}};
  int x = 10;
  for (const auto& [text, seg] : legend) {
    cv::line(img, {x, 44}, {x + 24, 44}, colour(seg), 3, cv::LINE_AA);
    cv::putText(img, text, {x + 30, 49}, cv::FONT_HERSHEY_SIMPLEX, 0.45, {0, 0, 0}, 1, cv::LINE_AA);
    x += 130;
  }
  cv::putText(img, "no-fly old: pink /  no-fly new: violet \\", {10, 70}, cv::FONT_HERSHEY_SIMPLEX, 0.45, {60, 60, 60},
              1, cv::LINE_AA);
  Image out;
  out.width = img.cols;
  out.height = img.rows;
  out.bgr.assign(img.data, img.data + img.total() * img.elemSize());
  return out;
}

Result<bool> write_png(const Image& image, const std::filesystem::path& path) {
  if (image.width <= 0 || image.height <= 0) return Failure{"empty image"};
  const cv::Mat m(image.height, image.width, CV_8UC3, const_cast<std::uint8_t*>(image.bgr.data()));
  try {
    if (!cv::imwrite(path.string(), m)) return Failure{"cannot write " + path.string()};
  } catch (const cv::Exception& e) {
    return Failure{"cannot write " + path.string() + ": " + e.what()};
  }
  return true;
}

}  // namespace ama::viewer
