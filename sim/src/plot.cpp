// Trajectory plots (report.hpp, writeTrajectoryPng) with OpenCV, world frame seen from above:
// +x to the right, +y up.
#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <span>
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

}  // namespace sngnn2d::sim
