// Trajectory plots (report.hpp, writeTrajectoryPng) with OpenCV, world frame seen from above:
// +x to the right, +y up.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <span>
#include <string>
#include <vector>

#include "sngnn2d/base/file_io.hpp"
#include "sngnn2d/errors.hpp"
#include "sngnn2d/sim/report.hpp"

namespace sngnn2d::sim {
namespace {

cv::Scalar methodColour(const std::string& method, std::size_t k) {  // BGR
  if (method == "plain") return {110, 110, 110};
  if (method == "gmm") return {200, 110, 20};
  if (method == "sngnn2d") return {40, 40, 220};
  if (method == "gmm-vel") return {0, 140, 200};
  if (method == "sngnn2d-dynamic") return {0, 150, 0};
  if (method == "sngnn2d-rollout") return {150, 0, 150};
  static const cv::Scalar palette[] = {{0, 150, 0}, {150, 0, 150}, {0, 140, 200}};
  return palette[k % 3];
}

}  // namespace

void writeTrajectoryPng(const World& world, const std::vector<const EpisodeResult*>& runs,
                        const std::filesystem::path& path, double pixels_per_m) {
  if (world.room.empty()) throw ConfigError("writeTrajectoryPng: the world has no room");
  Point2 lo = world.room.front(), hi = world.room.front();
  for (const Point2& p : world.room) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double k = pixels_per_m;
  const int margin = 30;
  const int legend = 24 * static_cast<int>(runs.size() + 1) + 10;
  const int room_width = static_cast<int>(std::ceil((hi.x() - lo.x()) * k)) + 2 * margin;
  const int width = std::max(room_width, 560);  // room for the legend
  const int x_shift = (width - room_width) / 2;
  const int height = static_cast<int>(std::ceil((hi.y() - lo.y()) * k)) + 2 * margin + legend;
  cv::Mat img(height, width, CV_8UC3, cv::Scalar(235, 235, 235));
  auto px = [&](const Point2& p) {
    return cv::Point(static_cast<int>(std::lround(x_shift + margin + (p.x() - lo.x()) * k)),
                     static_cast<int>(std::lround(margin + (hi.y() - p.y()) * k)));
  };
  auto poly = [&](const std::vector<Point2>& pts) {
    std::vector<cv::Point> out;
    out.reserve(pts.size());
    for (const Point2& p : pts) out.push_back(px(p));
    return out;
  };
  const int lw = 2;
  // Room: white floor, black walls.
  const std::vector<std::vector<cv::Point>> room{poly(world.room)};
  cv::fillPoly(img, room, cv::Scalar(255, 255, 255), cv::LINE_AA);
  // 1 m grid ticks on the floor.
  for (double x = std::ceil(lo.x()); x <= hi.x(); x += 1.0) {
    cv::line(img, px({x, lo.y()}), px({x, hi.y()}), cv::Scalar(242, 242, 242), 1);
  }
  for (double y = std::ceil(lo.y()); y <= hi.y(); y += 1.0) {
    cv::line(img, px({lo.x(), y}), px({hi.x(), y}), cv::Scalar(242, 242, 242), 1);
  }
  cv::polylines(img, room, true, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
  // Interactions (cyan), under the entities.
  const std::vector<Segment> inter =
      interactionSegments(world.humans, world.objects, world.interactions);
  for (const Segment& s : inter) {
    cv::line(img, px(s.a), px(s.b), cv::Scalar(210, 200, 0), 3, cv::LINE_AA);
  }
  // Objects (orange).
  for (const SimObject& o : world.objects) {
    const std::vector<std::vector<cv::Point>> fp{poly(o.footprint())};
    cv::fillPoly(img, fp, cv::Scalar(60, 150, 245), cv::LINE_AA);
    cv::polylines(img, fp, true, cv::Scalar(20, 90, 180), 1, cv::LINE_AA);
  }
  // Walking humans' tracks of the first run (light red), then every human at its start.
  if (!runs.empty() && runs.front() != nullptr) {
    const EpisodeResult& r0 = *runs.front();
    for (std::size_t h = 0; h < r0.human_paths.size() && h < world.humans.size(); ++h) {
      if (!world.humans[h].walking || r0.human_paths[h].size() < 2) continue;
      cv::polylines(img, std::vector<std::vector<cv::Point>>{poly(r0.human_paths[h])}, false,
                    cv::Scalar(170, 170, 250), 2, cv::LINE_AA);
    }
  }
  const int hr = std::max(3, static_cast<int>(std::lround(0.25 * k)));
  for (const SimHuman& h : world.humans) {
    const cv::Scalar col = h.walking ? cv::Scalar(130, 100, 230) : cv::Scalar(40, 40, 200);
    cv::circle(img, px(h.position), hr, col, cv::FILLED, cv::LINE_AA);
    cv::line(img, px(h.position), px(h.position + 0.45 * headingVector(h.yaw)), cv::Scalar(0, 0, 0),
             2, cv::LINE_AA);
  }
  // Robot paths.
  for (std::size_t i = 0; i < runs.size(); ++i) {
    if (runs[i] == nullptr || runs[i]->robot_path.size() < 2) continue;
    cv::polylines(img, std::vector<std::vector<cv::Point>>{poly(runs[i]->robot_path)}, false,
                  methodColour(runs[i]->method, i), lw + 1, cv::LINE_AA);
  }
  // Start (green disc of the robot's size, heading line) and goal (green ring).
  const int rr = std::max(3, static_cast<int>(std::lround(0.3 * k)));
  cv::circle(img, px(world.robot_start), rr, cv::Scalar(60, 170, 60), 2, cv::LINE_AA);
  cv::line(img, px(world.robot_start),
           px(world.robot_start + 0.45 * headingVector(world.robot_start_yaw)),
           cv::Scalar(60, 170, 60), 2, cv::LINE_AA);
  cv::circle(img, px(world.robot_goal), rr, cv::Scalar(60, 170, 60), cv::FILLED, cv::LINE_AA);
  // Legend.
  int y = height - legend + 18;
  const std::string title = "S_" + world.scenario + " seed " + std::to_string(world.seed) +
                            ". People: standing red, walking violet (track pink). Start ring, goal "
                            "disc.";
  cv::putText(img, title, cv::Point(8, y), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1,
              cv::LINE_AA);
  for (std::size_t i = 0; i < runs.size(); ++i) {
    if (runs[i] == nullptr) continue;
    y += 24;
    const EpisodeResult& r = *runs[i];
    cv::line(img, cv::Point(10, y - 4), cv::Point(40, y - 4), methodColour(r.method, i), 3,
             cv::LINE_AA);
    char text[200];
    std::snprintf(text, sizeof text, "%s: %s, tau %.1f s, d_t %.1f m, CHC %.1f, collisions %d",
                  r.method.c_str(), r.reached ? "reached" : "timeout", r.metrics.tau, r.metrics.d_t,
                  r.metrics.chc, r.collisions.total());
    cv::putText(img, text, cv::Point(48, y), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1,
                cv::LINE_AA);
  }
  std::vector<std::uint8_t> png;
  if (!cv::imencode(".png", img, png)) {
    throw FileError("writeTrajectoryPng: cannot encode the PNG of " + path.string());
  }
  writeFileAtomic(path, std::span<const std::uint8_t>(png));
}

void writeSweepPng(const std::vector<SweepPoint>& points, const std::vector<SweepPoint>& reference,
                   const std::string& reference_name, const std::string& title,
                   const std::filesystem::path& path) {
  // Curves in first-seen order: (name, colour, points in weight order).
  struct Curve {
    std::string name;
    cv::Scalar colour;
    int thickness = 2;
    std::vector<const SweepPoint*> pts;
  };
  std::vector<Curve> curves;
  const auto add = [&curves](const std::vector<SweepPoint>& from, const std::string& label,
                             bool thin) {
    for (const SweepPoint& p : from) {
      const std::string name = label.empty() ? p.method : label;
      auto it = std::find_if(curves.begin(), curves.end(),
                             [&name](const Curve& c) { return c.name == name; });
      if (it == curves.end()) {
        cv::Scalar colour = methodColour(p.method, curves.size());
        if (thin) colour = (colour + cv::Scalar(255, 255, 255)) * 0.5;
        curves.push_back({name, colour, thin ? 1 : 2, {}});
        it = curves.end() - 1;
      }
      it->pts.push_back(&p);
    }
  };
  add(reference, reference_name, true);
  add(points, "", false);
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  for (const Curve& c : curves) {
    for (const SweepPoint* p : c.pts) {
      const double x = p->summary.d_t.mean, y = p->summary.si_p.mean;
      if (!std::isfinite(x) || !std::isfinite(y)) continue;
      x0 = std::min(x0, x);
      x1 = std::max(x1, x);
      y0 = std::min(y0, y);
      y1 = std::max(y1, y);
    }
  }
  if (!std::isfinite(x0)) x0 = 0.0, x1 = 1.0, y0 = 0.0, y1 = 1.0;
  const double px_pad = std::max(0.05, 0.08 * (x1 - x0)), py_pad = std::max(0.5, 0.08 * (y1 - y0));
  x0 -= px_pad, x1 += px_pad, y0 -= py_pad, y1 += py_pad;
  const int w = 760, plot_h = 520, left = 70, right = 20, top = 40, bottom = 50;
  const int legend = 22 * static_cast<int>(curves.size()) + 10;
  const int h = plot_h + top + bottom + legend;
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  const auto px = [&](double x, double y) {
    return cv::Point(
        static_cast<int>(std::lround(left + (x - x0) / (x1 - x0) * (w - left - right))),
        static_cast<int>(std::lround(top + (y1 - y) / (y1 - y0) * plot_h)));
  };
  cv::rectangle(img, cv::Point(left, top), cv::Point(w - right, top + plot_h), cv::Scalar(0, 0, 0),
                1);
  // Ticks: 0.1 / 0.2 / 0.5 m and 1 / 2 / 5 / 10 points, whichever gives 4 to 10 ticks.
  const auto step = [](double span) {
    for (double s : {0.05, 0.1, 0.2, 0.25, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0}) {
      if (span / s <= 10.0) return s;
    }
    return 50.0;
  };
  const double sx = step(x1 - x0), sy = step(y1 - y0);
  char label[64];
  for (double x = std::ceil(x0 / sx) * sx; x <= x1; x += sx) {
    cv::line(img, px(x, y0), px(x, y1), cv::Scalar(235, 235, 235), 1);
    std::snprintf(label, sizeof label, "%.2f", x);
    cv::putText(img, label, px(x, y0) + cv::Point(-14, 18), cv::FONT_HERSHEY_SIMPLEX, 0.4,
                cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  for (double y = std::ceil(y0 / sy) * sy; y <= y1; y += sy) {
    cv::line(img, px(x0, y), px(x1, y), cv::Scalar(235, 235, 235), 1);
    std::snprintf(label, sizeof label, "%.1f", y);
    cv::putText(img, label, px(x0, y) + cv::Point(-45, 4), cv::FONT_HERSHEY_SIMPLEX, 0.4,
                cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  cv::rectangle(img, cv::Point(left, top), cv::Point(w - right, top + plot_h), cv::Scalar(0, 0, 0),
                1);
  cv::putText(img, title + ": si_p (%) against d_t (m), labels = w", cv::Point(left, 25),
              cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  cv::putText(img, "d_t (m)", cv::Point(w / 2 - 20, top + plot_h + 40), cv::FONT_HERSHEY_SIMPLEX,
              0.45, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  for (const Curve& c : curves) {
    std::vector<cv::Point> line;
    for (const SweepPoint* p : c.pts) {
      const double x = p->summary.d_t.mean, y = p->summary.si_p.mean;
      if (std::isfinite(x) && std::isfinite(y)) line.push_back(px(x, y));
    }
    if (line.size() >= 2) {
      cv::polylines(img, std::vector<std::vector<cv::Point>>{line}, false, c.colour, c.thickness,
                    cv::LINE_AA);
    }
    std::size_t k = 0;
    for (const SweepPoint* p : c.pts) {
      const double x = p->summary.d_t.mean, y = p->summary.si_p.mean;
      if (!std::isfinite(x) || !std::isfinite(y)) continue;
      cv::circle(img, line[k++], 4, c.colour, cv::FILLED, cv::LINE_AA);
      std::snprintf(label, sizeof label, "%g", p->weight);
      cv::putText(img, label, px(x, y) + cv::Point(5, -5), cv::FONT_HERSHEY_SIMPLEX, 0.4, c.colour,
                  1, cv::LINE_AA);
    }
  }
  int y = top + plot_h + bottom + 16;
  for (const Curve& c : curves) {
    cv::line(img, cv::Point(left, y - 4), cv::Point(left + 30, y - 4), c.colour, 3, cv::LINE_AA);
    cv::putText(img, c.name, cv::Point(left + 38, y), cv::FONT_HERSHEY_SIMPLEX, 0.45,
                cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    y += 22;
  }
  std::vector<std::uint8_t> png;
  if (!cv::imencode(".png", img, png)) {
    throw FileError("writeSweepPng: cannot encode the PNG of " + path.string());
  }
  writeFileAtomic(path, std::span<const std::uint8_t>(png));
}

}  // namespace sngnn2d::sim
