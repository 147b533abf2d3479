# sngnn2d::training: the SocNav1-style scenario generator, the 2D dataset bootstrap and the trainers.
# Depends on the engine; Boost.Geometry (header-only) does the polygon work of the generator.
find_package(Boost REQUIRED)

sngnn2d_add_library(NAME training
  PUBLIC_DEPS sngnn2d::engine Boost::headers
  BUILD_ONLY_DEPS nlohmann_json::nlohmann_json
  SOURCES
  src/generator.cpp
  src/bootstrap.cpp
  src/teacher.cpp
  src/backward.cpp
  src/network.cpp
  src/optimizer.cpp
  src/checkpoint.cpp
  src/trainer.cpp
  src/fit.cpp
  src/eval.cpp
)
# Boost 1.74's own headers include a deprecated header of theirs; silence its note.
target_compile_definitions(sngnn2d_training PUBLIC BOOST_ALLOW_DEPRECATED_HEADERS)
