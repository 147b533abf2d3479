# An application outside the sngnn2d tree that uses the installed package (README.md here):
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<sngnn2d prefix> && cmake --build build
cmake_minimum_required(VERSION 3.20)
project(sngnn2d_find_package_consumer LANGUAGES CXX)

# The engine is all `consumer` needs; the component is used when it is installed.
find_package(sngnn2d 0.1 CONFIG REQUIRED COMPONENTS engine OPTIONAL_COMPONENTS component)
message(STATUS "sngnn2d ${sngnn2d_VERSION} from ${sngnn2d_DIR}, models in ${SNGNN2D_MODEL_DIR}")

add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE sngnn2d::engine)
# The package says where its shipped models are installed.
target_compile_definitions(consumer PRIVATE SNGNN2D_MODEL_DIR="${SNGNN2D_MODEL_DIR}")

if(sngnn2d_component_FOUND)
  add_executable(component_consumer component_main.cpp)
  target_link_libraries(component_consumer PRIVATE sngnn2d::component)
  target_compile_definitions(component_consumer PRIVATE SNGNN2D_QOS_FILE="${SNGNN2D_QOS_FILE}")
endif()
