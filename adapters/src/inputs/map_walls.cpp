// Walls from the static map (inputs/map_walls.hpp): the map thresholded once, then per scene a
// window in the map's own cells, a flood fill from the robot, the region's outer contour,
// approxPolyDP, a half-cell offset and the robot frame.
//
// Coordinates inside: "grid units" are cells along the grid's own axes, with (0, 0) the outer
// corner of cell (0, 0), so cell (i, j) spans [i, i + 1] x [j, j + 1] and is centred at
// (i + 0.5, j + 0.5). A map-frame point P is at grid units G = R(-origin.yaw) (P - origin) / a.
// With the robot at grid units G_r and heading `rel = yaw - origin.yaw` in grid axes, a point at
// grid units G is in the robot frame at
//   p = a R(-rel) (G - G_r)                                                    [m]
// (P = origin + a R(origin.yaw) G and p = R(-yaw) (P - t), t = origin + a R(origin.yaw) G_r).
#include "sngnn2d/adapters/inputs/map_walls.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "../detail.hpp"
#include "sngnn2d/base/check.hpp"
#include "sngnn2d/validate.hpp"

namespace sngnn2d::adapters {

namespace {

constexpr std::string_view kWhere = "MapWalls";
// Largest window crop [cells]: 2000 x 2000 (a 10 m window at 7 mm), a few MB of masks a scene.
constexpr double kMaxCropCells = 4'000'000.0;
// Raising the approxPolyDP tolerance by 1.5 at most this many times (1.5^60 cells covers any
// window).
constexpr int kMaxSimplifySteps = 60;

void requireMap(bool ok, std::string_view field, double value, std::string_view requirement) {
  if (!ok) throw InvalidMapError(check::message(kWhere, field, value, requirement));
}

/// Side of the square crop that holds the window at any heading [cells].
double cropSide(double window_m, double resolution) {
  return window_m / resolution * std::sqrt(2.0) + 4.0;
}

/// The polygon moved `d` outwards (counter-clockwise input), vertex by vertex along the mitre of
/// its two edges' outward normals; the mitre is capped at 2 d (sharp spikes).
std::vector<Eigen::Vector2d> offsetOutwards(const std::vector<Eigen::Vector2d>& p, double d) {
  const std::size_t n = p.size();
  std::vector<Eigen::Vector2d> out(n);
  auto outward = [](const Eigen::Vector2d& e) {  // right-hand normal: outwards for CCW
    return Eigen::Vector2d(e.y(), -e.x()).normalized();
  };
  for (std::size_t k = 0; k < n; ++k) {
    const Eigen::Vector2d n1 = outward(p[k] - p[(k + n - 1) % n]);
    const Eigen::Vector2d n2 = outward(p[(k + 1) % n] - p[k]);
    const double denom = 1.0 + n1.dot(n2);
    Eigen::Vector2d m = n1 + n2;
    if (denom >= 0.5) {
      m /= denom;  // |m| = 1 / cos(half the turn) <= 2
    } else if (m.norm() > 1e-9) {
      m = m.normalized() * 2.0;
    } else {
      m = n1;  // the edges fold back on themselves
    }
    out[k] = p[k] + d * m;
  }
  return out;
}

}  // namespace

std::string_view toString(WallsOutcome outcome) {
  switch (outcome) {
    case WallsOutcome::Closed:
      return "closed";
    case WallsOutcome::OpenToWindow:
      return "open to the window";
    case WallsOutcome::RobotInObstacle:
      return "robot in an obstacle";
    case WallsOutcome::NoKnownFreeSpace:
      return "no known free space";
    case WallsOutcome::TooSmall:
      return "too small";
  }
  return "unknown outcome";
}

void MapWallsOptions::validate() const {
  constexpr std::string_view where = "MapWallsOptions::validate";
  check::that(occupied_threshold >= 1 && occupied_threshold <= 100, where, "occupied_threshold",
              occupied_threshold, "must be in [1, 100]");
  check::inRange(window_m, 1.0, 50.0, where, "window_m");
  check::inRange(simplify_tolerance_cells, 0.1, 20.0, where, "simplify_tolerance_cells");
  check::that(max_points >= 3 && max_points <= 256, where, "max_points",
              static_cast<double>(max_points), "must be in [3, 256]");
  check::inRange(seed_search_radius_m, 0.0, 2.0, where, "seed_search_radius_m");
}

MapWalls::MapWalls(const OccupancyGrid& map, const MapWallsOptions& options)
    : options_(options),
      frame_id_(map.frame_id),
      resolution_(map.resolution),
      width_(map.width),
      height_(map.height),
      origin_(map.origin) {
  options_.validate();
  requireMap(std::isfinite(map.resolution) && map.resolution > 0.0, "map.resolution",
             map.resolution, "must be finite and > 0");
  requireMap(map.width >= 1 && map.width <= static_cast<std::uint32_t>(kMaxGridSide), "map.width",
             map.width, "must be in [1, " + std::to_string(kMaxGridSide) + "]");
  requireMap(map.height >= 1 && map.height <= static_cast<std::uint32_t>(kMaxGridSide),
             "map.height", map.height, "must be in [1, " + std::to_string(kMaxGridSide) + "]");
  const double cells = static_cast<double>(map.width) * map.height;
  requireMap(cells <= static_cast<double>(kMaxGridCells), "map.width * map.height", cells,
             "must be <= " + std::to_string(kMaxGridCells));
  requireMap(map.data.size() == static_cast<std::size_t>(cells), "map.data.size()",
             static_cast<double>(map.data.size()),
             "must equal width * height = " + check::num(cells));
  requireMap(std::isfinite(map.origin.x), "map.origin.x", map.origin.x, "is not finite");
  requireMap(std::isfinite(map.origin.y), "map.origin.y", map.origin.y, "is not finite");
  requireMap(std::isfinite(map.origin.yaw), "map.origin.yaw", map.origin.yaw, "is not finite");
  const double side = cropSide(options_.window_m, map.resolution);
  check::that(side * side <= kMaxCropCells, kWhere, "options.window_m", options_.window_m,
              "needs a crop of " + check::num(std::ceil(side)) + "^2 cells at resolution " +
                  check::num(map.resolution) + " m, above the " + check::num(kMaxCropCells) +
                  " cells allowed: use a smaller window");

  classes_.resize(map.data.size());
  for (std::size_t k = 0; k < map.data.size(); ++k) {
    const int v = map.data[k];
    classes_[k] = v < 0 ? kUnknown : (v >= options_.occupied_threshold ? kOccupied : kFree);
  }
}

std::uint8_t MapWalls::cellClass(long long i, long long j) const {
  if (i < 0 || j < 0 || i >= static_cast<long long>(width_) ||
      j >= static_cast<long long>(height_)) {
    return kUnknown;
  }
  return classes_[static_cast<std::size_t>(j) * width_ + static_cast<std::size_t>(i)];
}

WallsResult MapWalls::wallsAround(const Pose2D& robot) const {
  detail::requireFinitePose(robot, "MapWalls::wallsAround", "robot_in_map");
  WallsResult result;
  const double a = resolution_;
  const double co = std::cos(origin_.yaw);
  const double so = std::sin(origin_.yaw);
  const double dx = robot.x - origin_.x;
  const double dy = robot.y - origin_.y;
  const double gx = (co * dx + so * dy) / a;  // the robot in grid units
  const double gy = (-so * dx + co * dy) / a;
  const double rel = robot.yaw - origin_.yaw;
  const double cr = std::cos(rel);
  const double sr = std::sin(rel);
  const double half = options_.window_m / (2.0 * a);  // [cells]
  const double extent = half * (std::abs(cr) + std::abs(sr));
  // The crop: every cell the window can touch, plus one cell all round (outside the window).
  const long long i0 = static_cast<long long>(std::floor(gx - extent)) - 1;
  const long long j0 = static_cast<long long>(std::floor(gy - extent)) - 1;
  const int w = static_cast<int>(static_cast<long long>(std::ceil(gx + extent)) + 1 - i0 + 1);
  const int h = static_cast<int>(static_cast<long long>(std::ceil(gy + extent)) + 1 - j0 + 1);

  // 1. Passable (free or unknown) cells inside the window; the window's outside; free cells.
  cv::Mat passable(h, w, CV_8UC1, cv::Scalar(0));
  cv::Mat outside(h, w, CV_8UC1, cv::Scalar(0));
  cv::Mat free(h, w, CV_8UC1, cv::Scalar(0));
  for (int v = 0; v < h; ++v) {
    auto* pass_row = passable.ptr<std::uint8_t>(v);
    auto* out_row = outside.ptr<std::uint8_t>(v);
    auto* free_row = free.ptr<std::uint8_t>(v);
    const double cy = static_cast<double>(j0 + v) + 0.5 - gy;
    for (int u = 0; u < w; ++u) {
      const double cx = static_cast<double>(i0 + u) + 0.5 - gx;
      const double ahead = cr * cx + sr * cy;  // the cell centre in robot axes [cells]
      const double left = -sr * cx + cr * cy;
      if (std::abs(ahead) > half || std::abs(left) > half) {
        out_row[u] = 255;
        continue;
      }
      const std::uint8_t c = cellClass(i0 + u, j0 + v);
      pass_row[u] = c == kOccupied ? 0 : 255;
      free_row[u] = c == kFree ? 255 : 0;
    }
  }

  // 2. The region containing the robot, seeded from the nearest passable cell if need be.
  cv::Point seed(static_cast<int>(std::floor(gx) - i0), static_cast<int>(std::floor(gy) - j0));
  if (passable.at<std::uint8_t>(seed) == 0) {
    // The nearest free cell within the radius, else the nearest unknown one: a robot in an
    // obstacle is far more likely beside the free space it drives in than beside unknown space.
    const double r = options_.seed_search_radius_m / a;  // [cells]
    const int reach = static_cast<int>(std::ceil(r));
    bool found = false;
    for (const bool want_free : {true, false}) {
      double best = r * r;
      for (int dv = -reach; dv <= reach; ++dv) {
        for (int du = -reach; du <= reach; ++du) {
          const cv::Point c(seed.x + du, seed.y + dv);
          if (c.x < 0 || c.y < 0 || c.x >= w || c.y >= h || passable.at<std::uint8_t>(c) == 0 ||
              (free.at<std::uint8_t>(c) != 0) != want_free) {
            continue;
          }
          // Distance from the robot to the cell's centre [cells].
          const double ex = static_cast<double>(i0 + c.x) + 0.5 - gx;
          const double ey = static_cast<double>(j0 + c.y) + 0.5 - gy;
          if (ex * ex + ey * ey <= best) {
            best = ex * ex + ey * ey;
            seed = c;
            found = true;
          }
        }
      }
      if (found) break;
    }
    if (!found) {
      result.outcome = WallsOutcome::RobotInObstacle;
      return result;
    }
  }
  cv::Mat fill_mask(h + 2, w + 2, CV_8UC1, cv::Scalar(0));
  cv::floodFill(passable, fill_mask, seed, cv::Scalar(255), nullptr, cv::Scalar(0), cv::Scalar(0),
                4 | cv::FLOODFILL_MASK_ONLY | (255 << 8));
  // A copy, not a view: floodFill sets the mask's one-pixel border to 1, and OpenCV's filters and
  // copyMakeBorder read the pixels around a view (its parent's), which would add the crop's edge.
  const cv::Mat region = fill_mask(cv::Rect(1, 1, w, h)).clone();
  result.region_cells = static_cast<std::size_t>(cv::countNonZero(region));
  if (cv::countNonZero(region & free) == 0) {
    result.outcome = WallsOutcome::NoKnownFreeSpace;
    return result;
  }
  cv::Mat grown;
  cv::dilate(region, grown, cv::getStructuringElement(cv::MORPH_CROSS, cv::Size(3, 3)));
  const bool open = cv::countNonZero(grown & outside) > 0;

  // 3. Outer contour, simplified to at most max_points vertices.
  cv::Mat padded;  // findContours sees a zero border
  cv::copyMakeBorder(region, padded, 1, 1, 1, 1, cv::BORDER_CONSTANT, cv::Scalar(0));
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(padded, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE, cv::Point(-1, -1));
  const auto largest =
      std::max_element(contours.begin(), contours.end(),
                       [](const auto& x, const auto& y) { return x.size() < y.size(); });
  std::vector<cv::Point> simplified;
  double tolerance = options_.simplify_tolerance_cells;
  if (largest != contours.end()) {
    for (int step = 0; step <= kMaxSimplifySteps; ++step) {
      cv::approxPolyDP(*largest, simplified, tolerance, /*closed=*/true);
      if (simplified.size() <= options_.max_points) break;
      tolerance *= 1.5;
    }
  }
  result.tolerance_cells = tolerance;
  if (simplified.size() < 3 || simplified.size() > options_.max_points) {
    result.outcome = WallsOutcome::TooSmall;
    return result;
  }

  // 4. Grid units (cell centres), counter-clockwise, half a cell outwards.
  std::vector<Eigen::Vector2d> poly;
  poly.reserve(simplified.size());
  for (const cv::Point& p : simplified) {
    poly.emplace_back(static_cast<double>(i0 + p.x) + 0.5, static_cast<double>(j0 + p.y) + 0.5);
  }
  if (signedArea(poly) < 0.0) std::reverse(poly.begin(), poly.end());
  poly = offsetOutwards(poly, 0.5);

  // 5. Robot frame: p = a R(-rel) (G - G_r).
  result.room.reserve(poly.size());
  for (const Eigen::Vector2d& g : poly) {
    const double ex = g.x() - gx;
    const double ey = g.y() - gy;
    result.room.emplace_back(a * (cr * ex + sr * ey), a * (-sr * ex + cr * ey));
  }
  if (signedArea(result.room) < SceneLimits{}.min_room_area_m2) {
    result.room.clear();
    result.outcome = WallsOutcome::TooSmall;
    return result;
  }
  result.outcome = open ? WallsOutcome::OpenToWindow : WallsOutcome::Closed;
  return result;
}

}  // namespace sngnn2d::adapters
