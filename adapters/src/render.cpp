// PNG heat maps with a legend and scene overlays; layout in render.hpp.
#include "sngnn2d/adapters/render.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <unordered_map>

#include "detail.hpp"
#include "sngnn2d/errors.hpp"

namespace sngnn2d::adapters {

namespace {

// Overlay colours, BGR.
const cv::Scalar kWallColour(255, 255, 255);
const cv::Scalar kHumanColour(60, 20, 220);
const cv::Scalar kObjectColour(0, 165, 255);
const cv::Scalar kInteractionColour(255, 255, 0);
const cv::Scalar kRobotFill(0, 0, 0);
const cv::Scalar kRobotEdge(255, 255, 255);
const cv::Scalar kLegendBackground(255, 255, 255);
const cv::Scalar kLegendText(0, 0, 0);

constexpr int kShift = 4;  // sub-pixel bits of the drawing calls
constexpr double kSubpixel = 1 << kShift;

// Applies the colour map to an 8-bit single-channel image, giving BGR.
cv::Mat colourise(const cv::Mat& gray8, ColourMap colour_map) {
  cv::Mat bgr;
  switch (colour_map) {
    case ColourMap::Gray:
      cv::cvtColor(gray8, bgr, cv::COLOR_GRAY2BGR);
      break;
    case ColourMap::Turbo:
      cv::applyColorMap(gray8, bgr, cv::COLORMAP_TURBO);
      break;
    case ColourMap::Inferno:
      cv::applyColorMap(gray8, bgr, cv::COLORMAP_INFERNO);
      break;
    case ColourMap::Viridis:
    default:
      cv::applyColorMap(gray8, bgr, cv::COLORMAP_VIRIDIS);
      break;
  }
  return bgr;
}

std::uint8_t toByte(float v) {
  return static_cast<std::uint8_t>(std::lround(std::clamp(v, 0.0F, 1.0F) * 255.0F));
}

cv::Point toCvPoint(const Eigen::Vector2d& p) {
  return {static_cast<int>(std::lround(p.x() * kSubpixel)),
          static_cast<int>(std::lround(p.y() * kSubpixel))};
}

void requireFiniteScene(const Scene& scene) {
  constexpr std::string_view where = "renderScene";
  const auto finite = [&](double v, const std::string& field) {
    check::finite<InvalidSceneError>(v, where, "scene." + field);
  };
  for (std::size_t k = 0; k < scene.humans.size(); ++k) {
    const auto& h = scene.humans[k];
    const std::string f = "humans[" + std::to_string(k) + "]";
    finite(h.x, f + ".x");
    finite(h.y, f + ".y");
    finite(h.yaw, f + ".yaw");
  }
  for (std::size_t k = 0; k < scene.objects.size(); ++k) {
    const auto& o = scene.objects[k];
    const std::string f = "objects[" + std::to_string(k) + "]";
    finite(o.x, f + ".x");
    finite(o.y, f + ".y");
    finite(o.yaw, f + ".yaw");
  }
  for (std::size_t k = 0; k < scene.room.size(); ++k) {
    const std::string f = "room[" + std::to_string(k) + "]";
    finite(scene.room[k].x(), f + ".x");
    finite(scene.room[k].y(), f + ".y");
  }
}

void drawScene(cv::Mat& canvas, const Scene& scene, const RenderOptions& o) {
  const int k = o.pixels_per_cell;
  const int thick = o.line_thickness_px;
  const auto px = [k](double x, double y) { return toCvPoint(pixelOfRobotPoint(x, y, k)); };
  const double metres_to_px = k / kCellSpacingM;

  if (scene.room.size() >= 2) {
    std::vector<cv::Point> poly;
    poly.reserve(scene.room.size());
    for (const auto& p : scene.room) poly.push_back(px(p.x(), p.y()));
    cv::polylines(canvas, poly, /*isClosed=*/true, kWallColour, thick, cv::LINE_AA, kShift);
  }

  std::unordered_map<EntityId, Eigen::Vector2d> where;
  for (const auto& h : scene.humans) where[h.id] = {h.x, h.y};
  for (const auto& ob : scene.objects) where[ob.id] = {ob.x, ob.y};
  for (const auto& in : scene.interactions) {
    const auto a = where.find(in.a);
    const auto b = where.find(in.b);
    if (a == where.end() || b == where.end()) continue;  // dangling ids: nothing to draw
    cv::line(canvas, px(a->second.x(), a->second.y()), px(b->second.x(), b->second.y()),
             kInteractionColour, thick, cv::LINE_AA, kShift);
  }

  const double half = o.object_side_m / 2.0;
  for (const auto& ob : scene.objects) {
    const double c = std::cos(ob.yaw);
    const double s = std::sin(ob.yaw);
    std::vector<cv::Point> square;
    for (const auto& [u, v] : {std::pair{half, half}, std::pair{-half, half},
                               std::pair{-half, -half}, std::pair{half, -half}}) {
      square.push_back(px(ob.x + c * u - s * v, ob.y + s * u + c * v));
    }
    cv::polylines(canvas, square, /*isClosed=*/true, kObjectColour, thick, cv::LINE_AA, kShift);
  }

  const int radius = static_cast<int>(std::lround(o.human_radius_m * metres_to_px * kSubpixel));
  for (const auto& h : scene.humans) {
    const cv::Point centre = px(h.x, h.y);
    cv::circle(canvas, centre, radius, kHumanColour, thick, cv::LINE_AA, kShift);
    const double reach = 2.0 * o.human_radius_m;
    cv::line(canvas, centre, px(h.x + reach * std::cos(h.yaw), h.y + reach * std::sin(h.yaw)),
             kHumanColour, thick, cv::LINE_AA, kShift);
  }

  // The robot: a triangle at the origin pointing ahead (+x, up in the image).
  const double r = std::max(0.2, 1.5 * kCellSpacingM);
  const std::vector<cv::Point> robot = {px(r, 0.0), px(-0.6 * r, 0.6 * r), px(-0.6 * r, -0.6 * r)};
  cv::fillConvexPoly(canvas, robot, kRobotFill, cv::LINE_AA, kShift);
  cv::polylines(canvas, robot, /*isClosed=*/true, kRobotEdge, 1, cv::LINE_AA, kShift);
}

void drawLegend(cv::Mat& legend, ValueKind kind, ColourMap colour_map) {
  legend.setTo(kLegendBackground);
  const int w = legend.cols;
  const int h = legend.rows;
  const int font = cv::FONT_HERSHEY_SIMPLEX;
  // Title: the value kind, shrunk to fit the strip.
  const std::string title = kind == ValueKind::Cost ? "cost" : "acceptability";
  double scale = 0.5;
  int baseline = 0;
  cv::Size size = cv::getTextSize(title, font, scale, 1, &baseline);
  while (size.width > w - 6 && scale > 0.2) {
    scale -= 0.05;
    size = cv::getTextSize(title, font, scale, 1, &baseline);
  }
  const int title_h = size.height + baseline + 6;
  cv::putText(legend, title, {3, size.height + 3}, font, scale, kLegendText, 1, cv::LINE_AA);

  // Bar from 1 (top) to 0 (bottom), labels to its right.
  const int label_h = cv::getTextSize("0", font, scale, 1, &baseline).height;
  const int top = title_h + label_h / 2 + 2;
  const int bottom = h - label_h / 2 - 4;
  const int bar_x0 = 6;
  const int bar_x1 = std::max(bar_x0 + 4, std::min(bar_x0 + 20, w / 2));
  if (bottom - top < 4) return;  // too small for a bar
  cv::Mat ramp(bottom - top + 1, 1, CV_8UC1);
  for (int y = 0; y < ramp.rows; ++y) {
    const float v = 1.0F - static_cast<float>(y) / static_cast<float>(ramp.rows - 1);
    ramp.at<std::uint8_t>(y, 0) = toByte(v);
  }
  cv::Mat ramp_bgr = colourise(ramp, colour_map);
  cv::Mat bar;
  cv::resize(ramp_bgr, bar, {bar_x1 - bar_x0, ramp.rows}, 0, 0, cv::INTER_NEAREST);
  bar.copyTo(legend(cv::Rect(bar_x0, top, bar.cols, bar.rows)));
  cv::rectangle(legend, {bar_x0 - 1, top - 1}, {bar_x1, bottom + 1}, kLegendText, 1);
  cv::putText(legend, "1", {bar_x1 + 4, top + label_h / 2}, font, scale, kLegendText, 1,
              cv::LINE_AA);
  cv::putText(legend, "0", {bar_x1 + 4, bottom + label_h / 2}, font, scale, kLegendText, 1,
              cv::LINE_AA);
}

cv::Mat renderBgr(const MapF& values, ValueKind kind, const Scene* scene, const RenderOptions& o) {
  constexpr std::string_view where = "renderScene";
  o.validate();
  requireMapSize(values, where, "values");
  requireFinite(values, where, "values", /*unit_range=*/true);
  if (kind != ValueKind::Cost && kind != ValueKind::Acceptability) {
    detail::throwConfig(where, "kind", static_cast<int>(kind), "is not a ValueKind");
  }
  if (scene != nullptr) requireFiniteScene(*scene);

  const int map_px = kMapSize * o.pixels_per_cell;
  cv::Mat canvas(map_px, map_px + o.legend_width_px, CV_8UC3, kLegendBackground);

  cv::Mat gray(kMapSize, kMapSize, CV_8UC1);
  for (int r = 0; r < kMapSize; ++r) {
    for (int c = 0; c < kMapSize; ++c) gray.at<std::uint8_t>(r, c) = toByte(values(r, c));
  }
  cv::Mat heat = colourise(gray, o.colour_map);
  cv::Mat map_roi = canvas(cv::Rect(0, 0, map_px, map_px));
  cv::resize(heat, map_roi, map_roi.size(), 0, 0, cv::INTER_NEAREST);
  if (scene != nullptr) drawScene(map_roi, *scene, o);  // drawing clips to the map's ROI
  if (o.legend_width_px > 0) {
    cv::Mat legend = canvas(cv::Rect(map_px, 0, o.legend_width_px, map_px));
    drawLegend(legend, kind, o.colour_map);
  }
  return canvas;
}

}  // namespace

void RenderOptions::validate() const {
  constexpr std::string_view where = "RenderOptions::validate";
  if (pixels_per_cell < 1 || pixels_per_cell > 64) {
    detail::throwConfig(where, "pixels_per_cell", pixels_per_cell, "must be in [1, 64]");
  }
  if (legend_width_px != 0 && (legend_width_px < 40 || legend_width_px > 1000)) {
    detail::throwConfig(where, "legend_width_px", legend_width_px, "must be 0 or in [40, 1000]");
  }
  if (colour_map != ColourMap::Viridis && colour_map != ColourMap::Turbo &&
      colour_map != ColourMap::Inferno && colour_map != ColourMap::Gray) {
    detail::throwConfig(where, "colour_map", static_cast<int>(colour_map), "is not a ColourMap");
  }
  detail::requirePositive(human_radius_m, where, "human_radius_m");
  detail::requirePositive(object_side_m, where, "object_side_m");
  if (line_thickness_px < 1 || line_thickness_px > 16) {
    detail::throwConfig(where, "line_thickness_px", line_thickness_px, "must be in [1, 16]");
  }
}

Eigen::Vector2d pixelOfRobotPoint(double x, double y, int pixels_per_cell) {
  const double k = pixels_per_cell;
  const double col = (kMapHalfWidthM - y) / kCellSpacingM;
  const double row = (kMapHalfWidthM - x) / kCellSpacingM;
  return {(col + 0.5) * k - 0.5, (row + 0.5) * k - 0.5};
}

std::array<std::uint8_t, 3> colourOf(float v, ColourMap colour_map) {
  cv::Mat one(1, 1, CV_8UC1, cv::Scalar(toByte(v)));
  const cv::Mat bgr = colourise(one, colour_map);
  const auto px = bgr.at<cv::Vec3b>(0, 0);
  return {px[2], px[1], px[0]};
}

RgbImage renderScene(const MapF& values, ValueKind kind, const Scene* scene,
                     const RenderOptions& options) {
  const cv::Mat bgr = renderBgr(values, kind, scene, options);
  RgbImage out;
  out.width = bgr.cols;
  out.height = bgr.rows;
  out.pixels.resize(static_cast<std::size_t>(bgr.total()) * 3);
  cv::Mat rgb(bgr.rows, bgr.cols, CV_8UC3, out.pixels.data());
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  return out;
}

void renderScenePng(const MapF& values, ValueKind kind, const Scene* scene,
                    const std::filesystem::path& path, const RenderOptions& options) {
  constexpr const char* where = "renderScenePng";
  const cv::Mat bgr = renderBgr(values, kind, scene, options);
  std::vector<std::uint8_t> png;
  if (!cv::imencode(".png", bgr, png)) {
    throw MapFileError(std::string(where) + ": " + path.string() + ": PNG encoding failed");
  }
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw MapFileError(std::string(where) + ": " + path.string() + ": cannot open");
  out.write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size()));
  out.close();
  if (!out) throw MapFileError(std::string(where) + ": " + path.string() + ": write failed");
}

void writeHeatmapPng(const MapF& values, ValueKind kind, const std::filesystem::path& path,
                     const RenderOptions& options) {
  renderScenePng(values, kind, nullptr, path, options);
}

}  // namespace sngnn2d::adapters
