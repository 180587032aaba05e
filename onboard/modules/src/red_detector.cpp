#include "ama/onboard/red_detector.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <numbers>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace ama::onboard {

RedDetection detect_red(const vehicle::CameraFrame& frame, const RedDetectorParams& params) {
  RedDetection r;
  if (frame.width == 0 || frame.height == 0 ||
      frame.bgr.size() != static_cast<std::size_t>(frame.width) * frame.height * 3)
    return r;
  cv::Mat bgr(static_cast<int>(frame.height), static_cast<int>(frame.width), CV_8UC3);
  std::memcpy(bgr.data, frame.bgr.data(), frame.bgr.size());
  cv::Mat hsv;
  cv::cvtColor(bgr, hsv, cv::COLOR_BGR2HSV);
  cv::Mat low;
  cv::Mat high;
  cv::inRange(hsv, cv::Scalar(0, params.saturation_min, params.value_min), cv::Scalar(params.hue_margin, 255, 255),
              low);
  cv::inRange(hsv, cv::Scalar(180 - params.hue_margin, params.saturation_min, params.value_min),
              cv::Scalar(180, 255, 255), high);
  const cv::Mat mask = low | high;
  const cv::Moments m = cv::moments(mask, true);
  r.fraction = m.m00 / (static_cast<double>(frame.width) * frame.height);
  r.found = r.fraction >= params.min_fraction && m.m00 > 0.0;
  if (m.m00 > 0.0) {
    r.centroid_x = m.m10 / m.m00;
    r.centroid_y = m.m01 / m.m00;
  }
  return r;
}

StartResult RedDetectorModule::start(std::string_view /*action*/, ModuleContext& context) {
  waiting_since_ = context.time();
  return StartResult::until({"red_found", "red_not_found"});
}

void RedDetectorModule::poll(ModuleContext& context, ModuleOutput& out) {
  if (!waiting_since_) return;
  const auto& f = context.frame();
  const bool at_pitch =
      !params_.pitch_deg || (f && std::abs(f->camera_pitch * 180.0 / std::numbers::pi - *params_.pitch_deg) <= 3.0);
  if (!f || f->time + 1e-9 < *waiting_since_ || !at_pitch) {
    if (context.time() > *waiting_since_ + params_.timeout_s) {
      waiting_since_.reset();
      char buf[96];
      std::snprintf(buf, sizeof buf, "process_image: no camera frame%s within %.1f s (is the camera on?)",
                    params_.pitch_deg ? " at the required pitch" : "", params_.timeout_s);
      out.faults.emplace_back(buf);
    }
    return;
  }
  last_ = detect_red(*context.frame(), params_);
  waiting_since_.reset();
  out.events.emplace_back(last_->found ? "red_found" : "red_not_found");
}

void register_vision_modules(ModuleRegistry& registry) {
  registry.add("red_detector", [](const ModulePackage& p) -> Result<std::unique_ptr<Module>> {
    try {
      RedDetectorParams r;
      const auto& j = p.parameters;
      if (j.contains("min_fraction")) r.min_fraction = j.at("min_fraction").get<double>();
      if (j.contains("saturation_min")) r.saturation_min = j.at("saturation_min").get<int>();
      if (j.contains("value_min")) r.value_min = j.at("value_min").get<int>();
      if (j.contains("hue_margin")) r.hue_margin = j.at("hue_margin").get<int>();
      if (j.contains("timeout_s")) r.timeout_s = j.at("timeout_s").get<double>();
      if (j.contains("pitch_deg")) r.pitch_deg = j.at("pitch_deg").get<double>();
      if (!(r.timeout_s > 0.0)) return Failure{"red_detector: timeout_s must be positive"};
      if (r.min_fraction < 0.0 || r.min_fraction > 1.0) return Failure{"red_detector: min_fraction must be in [0, 1]"};
      return std::unique_ptr<Module>(std::make_unique<RedDetectorModule>(r));
    } catch (const nlohmann::json::exception& e) {
      return Failure{"module '" + p.id + "' (red_detector): bad parameters: " + e.what()};
    }
  });
}

}  // namespace ama::onboard
