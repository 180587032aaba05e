#include "ama/onboard/red_detector.hpp"

#include <gtest/gtest.h>

#include <numbers>

#include "fake_vehicle.hpp"
#include "module_harness.hpp"

namespace ama::onboard {
namespace {

vehicle::CameraFrame frame_with_disk(std::uint32_t w, std::uint32_t h, int cx, int cy, int r,
                                     std::array<std::uint8_t, 3> bgr) {
  vehicle::CameraFrame f;
  f.width = w;
  f.height = h;
  f.bgr.assign(static_cast<std::size_t>(w) * h * 3, 0);
  for (std::uint32_t y = 0; y < h; ++y)
    for (std::uint32_t x = 0; x < w; ++x) {
      auto* p = &f.bgr[(static_cast<std::size_t>(y) * w + x) * 3];
      const int dx = static_cast<int>(x) - cx;
      const int dy = static_cast<int>(y) - cy;
      // Ground: dull green-grey.
      p[0] = 60;
      p[1] = 110;
      p[2] = 80;
      if (dx * dx + dy * dy <= r * r) {
        p[0] = bgr[0];
        p[1] = bgr[1];
        p[2] = bgr[2];
      }
    }
  return f;
}

TEST(RedDetector, FindsRedDiskAndItsCentroid) {
  const auto f = frame_with_disk(160, 120, 100, 40, 10, {20, 20, 220});
  const auto d = detect_red(f, {});
  EXPECT_TRUE(d.found);
  EXPECT_NEAR(d.centroid_x, 100.0, 0.5);
  EXPECT_NEAR(d.centroid_y, 40.0, 0.5);
  EXPECT_NEAR(d.fraction, 3.14159 * 100 / (160.0 * 120.0), 0.003);
}

TEST(RedDetector, IgnoresOtherColoursAndSpecks) {
  EXPECT_FALSE(detect_red(frame_with_disk(160, 120, 80, 60, 12, {220, 30, 30}), {}).found);  // blue
  EXPECT_FALSE(detect_red(frame_with_disk(160, 120, 80, 60, 1, {20, 20, 220}), {}).found);   // a few pixels
  EXPECT_FALSE(detect_red(vehicle::CameraFrame{}, {}).found);                                // empty
}

TEST(RedDetector, ModuleReportsOnTheNextFrame) {
  test::FakeVehicle v;
  test::Harness h(v);
  ModuleRegistry reg;
  register_vision_modules(reg);
  auto made = reg.create(ModulePackage{"red", "red_detector", {{"min_fraction", 0.001}}, {}});
  ASSERT_TRUE(made) << made.reason();
  auto& m = *made.value();
  ASSERT_TRUE(m.performs("process_image"));
  ASSERT_TRUE(m.start("process_image", h.context).ok);
  auto o = h.run(m, 0.5);
  EXPECT_TRUE(o.events.empty());  // no frame yet
  v.next_frame = frame_with_disk(160, 120, 50, 50, 15, {10, 10, 200});
  o = h.run(m, 0.5);
  EXPECT_EQ(o.events, std::vector<std::string>{"red_found"});
  ASSERT_TRUE(m.start("process_image", h.context).ok);
  v.next_frame = frame_with_disk(160, 120, 50, 50, 15, {10, 200, 10});
  o = h.run(m, 0.5);
  EXPECT_EQ(o.events, std::vector<std::string>{"red_not_found"});
  EXPECT_FALSE(reg.create(ModulePackage{"red", "red_detector", {{"min_fraction", 2.0}}, {}}));
}

TEST(RedDetector, NoCameraFrameWithinTheTimeoutIsAFault) {
  test::FakeVehicle v;
  test::Harness h(v);
  ModuleRegistry reg;
  register_vision_modules(reg);
  auto made = reg.create(ModulePackage{"red", "red_detector", {{"timeout_s", 2.0}}, {}});
  ASSERT_TRUE(made) << made.reason();
  auto& m = *made.value();
  ASSERT_TRUE(m.start("process_image", h.context).ok);
  auto o = h.run(m, 1.5);
  EXPECT_TRUE(o.events.empty() && o.faults.empty());  // still waiting
  o = h.run(m, 2.0);
  EXPECT_TRUE(o.events.empty());
  ASSERT_EQ(o.faults.size(), 1u);
  EXPECT_NE(o.faults[0].find("no camera frame within 2.0 s"), std::string::npos) << o.faults[0];
  EXPECT_FALSE(reg.create(ModulePackage{"red", "red_detector", {{"timeout_s", 0.0}}, {}}));
}

TEST(RedDetector, WithAPitchOnlyFramesTakenAtThatPitchCount) {
  test::FakeVehicle v;
  test::Harness h(v);
  ModuleRegistry reg;
  register_vision_modules(reg);
  auto made = reg.create(ModulePackage{"red", "red_detector", {{"pitch_deg", -90.0}}, {}});
  ASSERT_TRUE(made) << made.reason();
  auto& m = *made.value();
  ASSERT_TRUE(m.start("process_image", h.context).ok);
  auto forward = frame_with_disk(160, 120, 50, 50, 15, {10, 10, 200});
  forward.camera_pitch = 0.0;  // a red object ahead, seen with the camera still forward: not this cell
  v.next_frame = forward;
  auto o = h.run(m, 0.3);
  EXPECT_TRUE(o.events.empty() && o.faults.empty());
  auto down = frame_with_disk(160, 120, 50, 50, 15, {10, 200, 10});
  down.camera_pitch = -std::numbers::pi / 2;
  v.next_frame = down;
  o = h.run(m, 0.3);
  EXPECT_EQ(o.events, std::vector<std::string>{"red_not_found"});
}

TEST(Gimbal, OnBindPointsTheCamera) {
  test::FakeVehicle v;
  test::Harness h(v);
  auto made = builtin_module_registry().create(ModulePackage{"camera", "gimbal", {{"on_bind_deg", -90.0}}, {}});
  ASSERT_TRUE(made) << made.reason();
  made.value()->on_bind(h.context);
  for (int i = 0; i < 60; ++i) h.step();  // the gimbal slews
  EXPECT_NEAR(v.state().gimbal_pitch, -std::numbers::pi / 2, 0.05);
  EXPECT_FALSE(builtin_module_registry().create(ModulePackage{"camera", "gimbal", {{"on_bind_deg", -120.0}}, {}}));
}

}  // namespace
}  // namespace ama::onboard
