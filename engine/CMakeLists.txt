# sngnn2d::engine: scene model, SocNav1 I/O, graph builder, model file, R-GCN inference.
# Depends on Eigen only in its interface (nlohmann_json is private, header-only).
add_library(sngnn2d_engine
  src/base/byte_io.cpp
  src/base/file_io.cpp
  src/validate.cpp
  src/socnav1.cpp
  src/graph.cpp
  src/model.cpp
  src/gemm.cpp
  src/layers.cpp
  src/engine.cpp
)
add_library(sngnn2d::engine ALIAS sngnn2d_engine)
target_include_directories(sngnn2d_engine PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_compile_features(sngnn2d_engine PUBLIC cxx_std_20)
target_link_libraries(sngnn2d_engine
  PUBLIC Eigen3::Eigen Threads::Threads
  PRIVATE nlohmann_json::nlohmann_json sngnn2d_build_flags)
set_target_properties(sngnn2d_engine PROPERTIES POSITION_INDEPENDENT_CODE ON)
