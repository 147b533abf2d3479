// Loads the shipped SNGNN-2D model from the installed package, asks for the map of one scene (a
// person 1.5 m to the robot's left, facing it) and prints the map as ASCII art with a sanity line:
// the cost around the person must be higher than at the same place on the robot's right.
//
//   consumer [MODEL]     (default: <SNGNN2D_MODEL_DIR>/sngnn2d.model from find_package)
//
// Exit codes: 0 the map is sensible, 1 it is not, 3 the model cannot be loaded, 4 inference failed.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <numbers>
#include <string>
#include <utility>

#include "sngnn2d/engine.hpp"
#include "sngnn2d/model.hpp"
#include "sngnn2d/types.hpp"

namespace {

/// Mean cost (1 - acceptability) of the cells within `radius_m` of robot-frame point (x, y).
double meanCostAround(const sngnn2d::MapF& map, double x, double y, double radius_m) {
  double sum = 0.0;
  int cells = 0;
  for (int r = 0; r < sngnn2d::kMapSize; ++r) {
    for (int c = 0; c < sngnn2d::kMapSize; ++c) {
      const sngnn2d::Point2 p = sngnn2d::cellCentre({r, c});
      if (std::hypot(p.x() - x, p.y() - y) > radius_m) continue;
      sum += 1.0 - map(r, c);
      ++cells;
    }
  }
  return cells > 0 ? sum / cells : 0.0;
}

/// The map from above, robot facing up: every 4th row and 2nd column (characters are about twice
/// as tall as wide), darker characters for higher cost, R the robot, H the person.
void printMap(const sngnn2d::MapF& map, const sngnn2d::Human& person) {
  static constexpr char kRamp[] = " .:-=+*#%@";
  static constexpr int kRowStep = 4, kColStep = 2;
  // The printed character nearest to a cell.
  const auto printed = [](sngnn2d::CellIndex cell) {
    return sngnn2d::CellIndex{(cell.row + kRowStep / 2) / kRowStep,
                              (cell.col + kColStep / 2) / kColStep};
  };
  const auto robot = printed({sngnn2d::kCentreCell, sngnn2d::kCentreCell});
  const auto person_cell = sngnn2d::cellAt(person.x, person.y);
  for (int r = 0; r < sngnn2d::kMapSize; r += kRowStep) {
    std::string line;
    for (int c = 0; c < sngnn2d::kMapSize; c += kColStep) {
      const sngnn2d::CellIndex here{r / kRowStep, c / kColStep};
      if (here == robot) {
        line += 'R';
      } else if (person_cell && here == printed(*person_cell)) {
        line += 'H';
      } else {
        const double cost = std::clamp(1.0 - static_cast<double>(map(r, c)), 0.0, 1.0);
        line += kRamp[static_cast<int>(std::lround(cost * 9.0))];
      }
    }
    std::printf("|%s|\n", line.c_str());
  }
}

}  // namespace

int main(int argc, char** argv) {
  const std::filesystem::path model_file =
      argc > 1 ? std::filesystem::path(argv[1])
               : std::filesystem::path(SNGNN2D_MODEL_DIR) / "sngnn2d.model";
  sngnn2d::Model model;
  try {
    model = sngnn2d::loadModel(model_file);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "consumer: cannot load model '%s': %s\n", model_file.c_str(), e.what());
    return 3;
  }

  // The robot is at the origin facing +x; +y is its left.
  sngnn2d::Scene scene;
  scene.identifier = "person_on_the_left";
  sngnn2d::Human person;
  person.id = 1;
  person.x = 1.0;
  person.y = 1.5;
  person.yaw = -std::numbers::pi / 2.0;  // facing the robot's path
  scene.humans.push_back(person);
  scene.room = {{4.0, 4.0}, {-4.0, 4.0}, {-4.0, -4.0}, {4.0, -4.0}};

  sngnn2d::MapF map;
  try {
    const sngnn2d::Engine engine(std::move(model));
    engine.infer(scene, map);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "consumer: inference failed: %s\n", e.what());
    return 4;
  }

  std::printf("sngnn2d map of '%s' (8 m x 8 m, robot R facing up, person H; darker = costlier)\n",
              scene.identifier.c_str());
  printMap(map, person);
  const double left = meanCostAround(map, person.x, person.y, 1.0);
  const double right = meanCostAround(map, person.x, -person.y, 1.0);
  const bool sensible = left > right;
  std::printf("sanity: cost left %.3f right %.3f: %s\n", left, right,
              sensible ? "ok (higher next to the person)" : "NOT OK");
  return sensible ? 0 : 1;
}
