# sngnn2d::training: the SocNav1-style scenario generator, the 2D dataset bootstrap and the trainers.
# Depends on the engine; Boost.Geometry (header-only) does the polygon work of the generator.
find_package(Boost REQUIRED)

add_library(sngnn2d_training
  src/generator.cpp
  src/bootstrap.cpp
  src/backward.cpp
  src/network.cpp
  src/optimizer.cpp
  src/checkpoint.cpp
  src/trainer.cpp
  src/fit.cpp
  src/eval.cpp
)
add_library(sngnn2d::training ALIAS sngnn2d_training)
target_include_directories(sngnn2d_training PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_compile_features(sngnn2d_training PUBLIC cxx_std_20)
# Boost 1.74's own headers include a deprecated header of theirs; silence its note.
target_compile_definitions(sngnn2d_training PUBLIC BOOST_ALLOW_DEPRECATED_HEADERS)
target_link_libraries(sngnn2d_training
  PUBLIC sngnn2d::engine Boost::headers
  PRIVATE sngnn2d_build_flags nlohmann_json::nlohmann_json)
