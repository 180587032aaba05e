#include "ama/viewer/trajectory_plot.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "ama/viewer/draw.hpp"

namespace ama::viewer {
namespace {

TrajectoryPlot example() {
  TrajectoryPlot p;
  p.grid = {-5.0, -5.0, 10.0, 2, 3};
  p.no_fly_old = {1, 3, 5};
  p.no_fly_new = {0, 2, 4};
  p.title = "test";
  // Old along the left column, update along the bottom row, new up the right column.
  for (int i = 0; i <= 20; ++i) p.path.push_back({0.0, 20.0 * i / 20.0, PathSegment::old_mission});
  for (int i = 0; i <= 10; ++i) p.path.push_back({10.0 * i / 10.0, 20.0, PathSegment::update});
  for (int i = 0; i <= 20; ++i) p.path.push_back({10.0, 20.0 - 20.0 * i / 20.0, PathSegment::new_mission});
  return p;
}

TEST(TrajectoryPlot, SegmentsDrawnInTheirColours) {
  const auto p = example();
  const Image img = render_trajectory(p);
  ASSERT_GT(img.width, 0);
  ASSERT_EQ(img.bgr.size(), static_cast<std::size_t>(img.width) * img.height * 3);
  // The path is drawn through each point, offset for its segment kind.
  auto check = [&](double x, double y, PathSegment s) {
    const auto [c, r] = path_pixel(picture_frame(p), PathSample{x, y, s});
    EXPECT_EQ(img.at(c, r), segment_colour(s)) << x << "," << y;
  };
  check(0.0, 8.0, PathSegment::old_mission);
  check(5.0, 20.0, PathSegment::update);
  check(10.0, 8.0, PathSegment::new_mission);
  // A point far from the path in a cell that is no-fly for neither mission would be white; the
  // margin is white.
  const auto [c, r] = pixel_of(p, -12.0, -12.0);
  EXPECT_EQ(img.at(c, r), (std::vector<std::uint8_t>{255, 255, 255}));
}

TEST(TrajectoryPlot, MarksDrawnWhereTheyHappenedAndListedInTheirCell) {
  auto p = example();
  const Image plain = render_trajectory(p);
  p.marks.push_back({3.0, 3.0, "release[1]", PathSegment::old_mission});
  p.marks.push_back({3.2, 3.0, "release[1]", PathSegment::old_mission});
  p.marks.push_back({3.0, 13.0, "grab[2]", PathSegment::new_mission});
  const Image img = render_trajectory(p);
  const auto [c, r] = pixel_of(p, 3.0, 13.0);
  EXPECT_EQ(img.at(c, r), segment_colour(PathSegment::new_mission));
  // Two pixels left of the first release (the second, 0.2 m right of it, covers its right half).
  const auto [c0, r0] = pixel_of(p, 3.0, 3.0);
  EXPECT_EQ(img.at(c0 - 2, r0), segment_colour(PathSegment::old_mission));
  EXPECT_NE(plain.at(c0 - 2, r0), segment_colour(PathSegment::old_mission));
  // The label of cell 0 is written in its lower left corner, in the old mission's colour.
  const auto [lx, ly] = pixel_of(p, -5.0, -5.0);
  int coloured = 0;
  for (int y = ly - 24; y < ly; ++y)
    for (int x = lx; x < lx + 80; ++x) coloured += img.at(x, y) != plain.at(x, y);
  EXPECT_GT(coloured, 30);
}

TEST(TrajectoryPlot, OtherWorkspacesCellsWidenThePictureAndAreDrawn) {
  auto p = example();
  EXPECT_GT(pixel_of(p, 45.0, 10.0).first, render_trajectory(p).width);  // outside the plain picture
  p.other_cells.push_back({9, 40.0, 10.0, 10.0});                        // well right of the 2 x 3 grid
  const Image img = render_trajectory(p);
  EXPECT_LT(pixel_of(p, 45.0, 10.0).first, img.width);  // the picture widened to hold it
  // Its left edge is drawn (dashed: some pixels of the edge are grey).
  const auto [x, top] = pixel_of(p, 35.0, 15.0);
  const auto [x2, bottom] = pixel_of(p, 35.0, 5.0);
  EXPECT_EQ(x, x2);
  int grey = 0;
  for (int y = top; y <= bottom; ++y) grey += img.at(x, y) == std::vector<std::uint8_t>{150, 150, 150};
  EXPECT_GT(grey, 5);
  EXPECT_LT(grey, bottom - top + 1);  // dashed, not solid
}

TEST(TrajectoryPlot, ZonesBlockedCellsAndTheUpdatesMarkersAreDrawn) {
  auto p = example();
  const Image plain = render_trajectory(p);
  p.blocked = {5};
  p.zones.push_back({"Goal", ZoneKind::goal_new, {3}});
  p.marks.push_back({10.0, 20.0, "hot-swap", PathSegment::update, 12.0});
  const Image img = render_trajectory(p);
  // The blocked cell is filled dark grey (away from its hatching and the path: its corner).
  const auto [bx, by] = pixel_of(p, 14.0, 24.0);
  const auto blocked = img.at(bx, by);
  EXPECT_LT(blocked[0], 150);
  EXPECT_EQ(plain.at(bx, by)[0] > 150, true);
  // The goal cell is tinted green and outlined in the new mission's colour.
  const auto [gx, gy] = pixel_of(p, 5.0, 7.5);
  int green = 0;
  for (int dx = -2; dx <= 2; ++dx) green += img.at(gx + dx, gy) == segment_colour(PathSegment::new_mission);
  EXPECT_GT(green, 0);
  // The hot-swap marker (a white diamond edged in black) and its label differ from the plain picture.
  const auto [hx, hy] = pixel_of(p, 10.0, 20.0);
  int changed = 0;
  for (int y = hy - 40; y < hy; ++y)
    for (int x = hx; x < hx + 120 && x < img.width; ++x) changed += img.at(x, y) != plain.at(x, y);
  EXPECT_GT(changed, 100);
}

TEST(TrajectoryPlot, APanelOverTimeWhenTheSamplesHaveTimes) {
  auto p = example();
  EXPECT_EQ(picture_frame(p).panel_height, 0);
  for (std::size_t i = 0; i < p.path.size(); ++i) {
    p.path[i].time = static_cast<double>(i);
    p.path[i].z = 10.0;
    p.path[i].battery = 100.0 - static_cast<double>(i);
  }
  const auto f = picture_frame(p);
  ASSERT_GT(f.panel_height, 0);
  EXPECT_GT(f.height, f.panel_top + f.panel_height);
  const Image img = render_trajectory(p);
  // Inside the panel, the bands take the segments' colours (tinted): the old mission's first,
  // the new mission's last.
  const auto band = [&](double fraction) {
    return img.at(static_cast<int>(56 + fraction * (f.width - 112)), f.panel_top + f.panel_height - 12);
  };
  EXPECT_NE(band(0.1), band(0.9));
  EXPECT_GT(band(0.1)[0], band(0.1)[2]);  // bluish (old)
  EXPECT_GT(band(0.9)[1], band(0.9)[2]);  // greenish (new)
}

TEST(TrajectoryPlot, WritesSvgForAVectorPicture) {
  auto p = example();
  p.zones.push_back({"Goal", ZoneKind::goal_new, {3}});
  const auto path = std::filesystem::temp_directory_path() / "ama_viewer_test.svg";
  ASSERT_TRUE(is_svg(path.string()));
  ASSERT_TRUE(write_picture(p, path).ok());
  std::ifstream in(path);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("<svg"), std::string::npos);
  EXPECT_NE(text.find("<path"), std::string::npos);
  std::filesystem::remove(path);
  EXPECT_FALSE(write_picture(p, "/no-such-dir/x.svg").ok());
  EXPECT_FALSE(write_picture(p, "/no-such-dir/x.png").ok());
}

TEST(TrajectoryPlot, WritesAPng) {
  const auto path = std::filesystem::temp_directory_path() / "ama_viewer_test.png";
  ASSERT_TRUE(write_png(render_trajectory(example()), path).ok());
  EXPECT_GT(std::filesystem::file_size(path), 1000u);
  std::filesystem::remove(path);
  EXPECT_FALSE(write_png(Image{}, path).ok());
}

}  // namespace
}  // namespace ama::viewer
