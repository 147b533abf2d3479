// Test helpers for checks of a trained model on scenes whose answer is obvious
// (tests/engine/test_trained_model.cpp, test_rollout.cpp, tests/training/test_student.cpp): the
// room they share and the mean cost around a robot-frame point.
#pragma once

#include "sngnn2d/engine.hpp"

namespace sngnn2d::test {

/// An empty scene in a 7.5 m x 7 m room around the robot (x from -3.5 to 4, y from -3.5 to 3.5).
inline Scene room() {
  Scene s;
  s.room = {{-3.5, -3.5}, {4.0, -3.5}, {4.0, 3.5}, {-3.5, 3.5}};
  return s;
}

/// Mean cost (1 - acceptability) over the cells within `radius` of robot-frame point (x, y).
inline double meanCost(const MapF& acceptability, double x, double y, double radius) {
  double sum = 0.0;
  int n = 0;
  for (int r = 0; r < kMapSize; ++r) {
    for (int c = 0; c < kMapSize; ++c) {
      if ((cellCentre({r, c}) - Point2(x, y)).norm() > radius) continue;
      sum += 1.0 - acceptability(r, c);
      ++n;
    }
  }
  return sum / n;
}

}  // namespace sngnn2d::test
