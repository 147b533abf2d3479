# sngnn2d::sim: a lean 2D navigation simulator (rooms, standing and walking humans steered by a
# social force model, a disc robot), the Gaussian proxemics (GMM) baseline, an 8-connected A*,
# a path-tracking controller, the paper's metrics and the report writers (docs/navigation.md).
# OpenCV (trajectory plots) and nlohmann_json (episodes.json) stay private.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)

sngnn2d_add_library(NAME sim
  PUBLIC_DEPS sngnn2d::engine sngnn2d::adapters
  PRIVATE_DEPS opencv_core opencv_imgproc opencv_imgcodecs
  BUILD_ONLY_DEPS nlohmann_json::nlohmann_json
  SOURCES
  src/geometry.cpp
  src/world.cpp
  src/social_force.cpp
  src/astar.cpp
  src/planner.cpp
  src/gmm.cpp
  src/controller.cpp
  src/metrics.cpp
  src/simulator.cpp
  src/navigation.cpp
  src/report.cpp
  src/plot.cpp
  src/snapshots.cpp
)
