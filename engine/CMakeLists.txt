# sngnn2d::engine: scene model, SocNav1 I/O, graph builder, model file, R-GCN inference.
# Depends on Eigen only in its interface (nlohmann_json is private, header-only).
sngnn2d_add_library(NAME engine
  PUBLIC_DEPS Eigen3::Eigen Threads::Threads
  BUILD_ONLY_DEPS nlohmann_json::nlohmann_json
  SOURCES
  src/base/byte_io.cpp
  src/base/file_io.cpp
  src/validate.cpp
  src/socnav1.cpp
  src/graph.cpp
  src/model.cpp
  src/model_file.cpp
  src/model_init.cpp
  src/gemm.cpp
  src/layers.cpp
  src/engine.cpp
  src/interactions.cpp
  src/motion.cpp
)
