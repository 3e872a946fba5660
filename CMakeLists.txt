cmake_minimum_required(VERSION 3.25)
project(strata VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(STRATA_BUILD_TESTS "Build the GoogleTest suite" ON)
option(STRATA_BUILD_BENCH "Build the Google Benchmark micro-benchmarks" ON)
option(STRATA_BUILD_FUZZ "Build the libFuzzer scene-loader harness (clang; see fuzz/)" OFF)
option(STRATA_UNITY_LIB "Compile strata_lib as a unity build (scripts/sanitizer-tests.sh)" OFF)

# Every dependency is a Debian 12 package (scripts/install-deps.sh installs them).
find_package(embree 3 REQUIRED)
find_package(TBB REQUIRED)
find_package(OpenEXR 3 REQUIRED)
find_package(tinyobjloader REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_library(STB_LIBRARY NAMES stb REQUIRED)  # Debian's libstb-dev ships the implementations

# Built-in scenes: every file under scenes/ compiled into the binary.
file(GLOB_RECURSE STRATA_SCENE_FILES CONFIGURE_DEPENDS "${CMAKE_SOURCE_DIR}/scenes/*")
set(EMBEDDED_SCENES_CPP "${CMAKE_BINARY_DIR}/generated/embedded_scenes.cpp")
add_custom_command(
  OUTPUT "${EMBEDDED_SCENES_CPP}"
  COMMAND ${CMAKE_COMMAND} -DSCENES_DIR=${CMAKE_SOURCE_DIR}/scenes -DOUTPUT=${EMBEDDED_SCENES_CPP}
          -P ${CMAKE_SOURCE_DIR}/cmake/EmbedScenes.cmake
  DEPENDS ${STRATA_SCENE_FILES} ${CMAKE_SOURCE_DIR}/cmake/EmbedScenes.cmake
  COMMENT "Embedding built-in scenes")

file(GLOB_RECURSE STRATA_SOURCES CONFIGURE_DEPENDS "${CMAKE_SOURCE_DIR}/src/strata/*.cpp")
list(FILTER STRATA_SOURCES EXCLUDE REGEX "(_test\\.cpp|/cli/main\\.cpp)$")

add_library(strata_lib STATIC ${STRATA_SOURCES} "${EMBEDDED_SCENES_CPP}")
set_target_properties(strata_lib PROPERTIES OUTPUT_NAME strata)
# A unity build compiles the headers the CLI files share (CLI11, nlohmann/json: most of the
# library's compile time) once per batch of files rather than once per file. Off by default: it
# hides a missing include and recompiles a whole batch for one edited file.
set_target_properties(strata_lib PROPERTIES UNITY_BUILD ${STRATA_UNITY_LIB})
target_include_directories(strata_lib PUBLIC "${CMAKE_SOURCE_DIR}/src")
target_compile_options(strata_lib PUBLIC -Wall -Wextra)
target_compile_definitions(strata_lib PRIVATE STRATA_VERSION="${PROJECT_VERSION}")
# Only the two files that run a script see the source tree's path, so a build in another checkout
# of the same sources recompiles (and ccache misses) only them.
set_source_files_properties(src/strata/cli/study_command.cpp src/strata/cli/mc_command.cpp
  PROPERTIES COMPILE_DEFINITIONS STRATA_SCRIPTS_DIR="${CMAKE_SOURCE_DIR}/scripts")
# The light BVH evaluates four children at once (lights/light_bvh.cpp): without errno to set,
# std::sqrt of four floats is one sqrtps (the values are the same).
set_source_files_properties(src/strata/lights/light_bvh.cpp PROPERTIES COMPILE_OPTIONS -fno-math-errno)
target_link_libraries(strata_lib
  PUBLIC embree TBB::tbb
  PRIVATE OpenEXR::OpenEXR tinyobjloader::tinyobjloader TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json
          CLI11::CLI11 fmt::fmt ${STB_LIBRARY})

add_executable(strata src/strata/cli/main.cpp)
target_link_libraries(strata PRIVATE strata_lib)

if(STRATA_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(STRATA_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(STRATA_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()
