#pragma once
/// The red-object detector (OpenCV; library ama_onboard_vision): thresholds red in HSV on camera
/// frames. `process_image` -> `red_found` | `red_not_found`, on the first frame taken after the
/// action started.

#include <optional>

#include "ama/onboard/module.hpp"

namespace ama::onboard {

struct RedDetectorParams {
  double min_fraction = 0.002;  ///< share of the image that must be red
  int saturation_min = 100;     ///< HSV S lower bound (0..255)
  int value_min = 70;           ///< HSV V lower bound (0..255)
  int hue_margin = 10;          ///< red hues: [0, margin] and [180 - margin, 180] (OpenCV's 0..180)
  double timeout_s = 5.0;       ///< no camera frame this long after process_image: a module fault
  /// Only frames taken with the camera at this pitch (within 3 degrees) are processed, e.g. -90 for
  /// a camera the gimbal points down; none: any frame.
  std::optional<double> pitch_deg;
};

struct RedDetection {
  bool found = false;
  double fraction = 0.0;    ///< red pixels / all pixels
  double centroid_x = 0.0;  ///< [px] when found
  double centroid_y = 0.0;  ///< [px]
};

/// Pure detection on one BGR frame.
[[nodiscard]] RedDetection detect_red(const vehicle::CameraFrame& frame, const RedDetectorParams& params);

class RedDetectorModule final : public Module {
 public:
  explicit RedDetectorModule(RedDetectorParams params) : params_(params) {}
  [[nodiscard]] bool performs(std::string_view action) const override { return action == "process_image"; }
  StartResult start(std::string_view action, ModuleContext& context) override;
  void poll(ModuleContext& context, ModuleOutput& out) override;
  [[nodiscard]] const std::optional<RedDetection>& last() const { return last_; }

 private:
  RedDetectorParams params_;
  std::optional<double> waiting_since_;
  std::optional<RedDetection> last_;
};

/// Adds the kind "red_detector" (parameters: the fields of RedDetectorParams).
void register_vision_modules(ModuleRegistry& registry);

}  // namespace ama::onboard
