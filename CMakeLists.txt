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
option(STRATA_BUILD_PYTHON "Build the Python module (python/) when pybind11 and Python are found" ON)
set(STRATA_PYTHON "/usr/bin/python3" CACHE FILEPATH
    "The Python the module is built and tested for (Debian's: its numpy and pytest)")

# Every dependency is a Debian 12 package (scripts/install-deps.sh installs them).
find_package(embree 3 REQUIRED)
find_package(TBB REQUIRED)
find_package(OpenEXR 3 REQUIRED)
find_package(tinyobjloader REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(ZLIB REQUIRED)  # gzip'd PLY meshes (scene/ply_mesh.cpp)
find_library(STB_LIBRARY NAMES stb REQUIRED)  # Debian's libstb-dev ships the implementations
# Optional: with MPI (Debian's libopenmpi-dev), `mpirun -n K strata render|study` spreads the work
# over K processes; without it strata builds and runs as one process, as ever.
set(MPI_CXX_SKIP_MPICXX ON)  # the C API; not the deprecated C++ bindings
find_package(MPI COMPONENTS CXX)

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
list(FILTER STRATA_SOURCES EXCLUDE REGEX "(_test\\.cpp|/cli/main\\.cpp|/view/.*)$")

add_library(strata_lib STATIC ${STRATA_SOURCES} "${EMBEDDED_SCENES_CPP}")
set_target_properties(strata_lib PROPERTIES OUTPUT_NAME strata)
# Position-independent, so that the Python module (a shared object) can link it. Without semantic
# interposition: -fPIC alone lets any exported function be replaced at load time, so GCC stops
# inlining and cloning them within their own file; strata is not a library anyone interposes.
# Measured in README "Python (issue 27)".
set_target_properties(strata_lib PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_compile_options(strata_lib PRIVATE -fno-semantic-interposition)
# A unity build compiles the headers the CLI files share (CLI11, nlohmann/json: most of the
# library's compile time) once per batch of files rather than once per file. Off by default: it
# hides a missing include and recompiles a whole batch for one edited file.
set_target_properties(strata_lib PROPERTIES UNITY_BUILD ${STRATA_UNITY_LIB})
target_include_directories(strata_lib PUBLIC "${CMAKE_SOURCE_DIR}/src")
target_compile_options(strata_lib PUBLIC -Wall -Wextra)
target_compile_definitions(strata_lib PRIVATE STRATA_VERSION="${PROJECT_VERSION}")
# --version: the commit (regenerated at every build, rewritten only when it changes), the build
# type and the versions of the libraries strata was built with.
add_custom_target(strata_git_commit
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR}
          -DOUTPUT=${CMAKE_BINARY_DIR}/generated/strata_commit.h -P ${CMAKE_SOURCE_DIR}/cmake/GitCommit.cmake
  BYPRODUCTS ${CMAKE_BINARY_DIR}/generated/strata_commit.h)
add_dependencies(strata_lib strata_git_commit)
# Only cli.cpp sees these, so the other files' flags (and their ccache entries) stay as they are.
set_source_files_properties(src/strata/cli/cli.cpp PROPERTIES
  INCLUDE_DIRECTORIES "${CMAKE_BINARY_DIR}/generated" COMPILE_DEFINITIONS
  "STRATA_BUILD_INFO=\"${CMAKE_BUILD_TYPE} build, Embree ${embree_VERSION}, oneTBB ${TBB_VERSION}, OpenEXR ${OpenEXR_VERSION}\"")

# The scripts are found beside the binary (cli/python_script.h): in the build tree through this
# link to the source tree's scripts/, installed in share/strata/scripts.
file(MAKE_DIRECTORY "${CMAKE_BINARY_DIR}/share/strata")
file(CREATE_LINK "${CMAKE_SOURCE_DIR}/scripts" "${CMAKE_BINARY_DIR}/share/strata/scripts" SYMBOLIC)
# The study's provenance names the commit too (cli/study_command.cpp).
set_source_files_properties(src/strata/cli/study_command.cpp PROPERTIES
  INCLUDE_DIRECTORIES "${CMAKE_BINARY_DIR}/generated")
# The light BVH evaluates eight children at once (lights/light_bvh.cpp): without errno to set,
# std::sqrt of eight floats is one vsqrtps (the values are the same). Its 8-float helpers are all
# inlined, so GCC's note that passing them by value would differ between AVX and baseline code
# (-Wpsabi) concerns no call that exists.
set_source_files_properties(src/strata/lights/light_bvh.cpp PROPERTIES COMPILE_OPTIONS
                            "-fno-math-errno;-Wno-psabi")
# Every MPI call is in distributed/mpi.cpp: only it sees MPI's headers and the switch, so the other
# files' flags (and their ccache entries) do not depend on whether MPI is installed.
if(MPI_CXX_FOUND)
  set_source_files_properties(src/strata/distributed/mpi.cpp PROPERTIES
    INCLUDE_DIRECTORIES "${MPI_CXX_INCLUDE_DIRS}" COMPILE_DEFINITIONS "STRATA_WITH_MPI=1;${MPI_CXX_COMPILE_DEFINITIONS}")
  target_link_libraries(strata_lib PRIVATE ${MPI_CXX_LIBRARIES})
endif()
target_link_libraries(strata_lib
  PUBLIC embree TBB::tbb
  PRIVATE OpenEXR::OpenEXR tinyobjloader::tinyobjloader TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json
          CLI11::CLI11 fmt::fmt ${STB_LIBRARY} ZLIB::ZLIB)

add_executable(strata src/strata/cli/main.cpp)
target_link_libraries(strata PRIVATE strata_lib)

# The live viewer (`strata view`, issue 26) is a program of its own, strata-view, so that strata
# itself never links against a display: `strata view` execs it from beside itself. SDL2 is in
# view/sdl_window.cpp alone; the rest of view/ (the session, the camera moves, the loop) is a
# library the tests link too.
find_package(SDL2 REQUIRED)
file(GLOB STRATA_VIEW_SOURCES CONFIGURE_DEPENDS "${CMAKE_SOURCE_DIR}/src/strata/view/*.cpp")
list(FILTER STRATA_VIEW_SOURCES EXCLUDE REGEX "(_test\\.cpp|/view_main\\.cpp|/sdl_window\\.cpp)$")
add_library(strata_view_lib STATIC ${STRATA_VIEW_SOURCES})
target_link_libraries(strata_view_lib PUBLIC strata_lib PRIVATE CLI11::CLI11 fmt::fmt)
add_executable(strata-view src/strata/view/view_main.cpp src/strata/view/sdl_window.cpp)
target_link_libraries(strata-view PRIVATE strata_view_lib SDL2::SDL2)
add_dependencies(strata strata-view)

# `make install` (PREFIX): the binary, the scripts it runs, the docs, the man page and the bash and
# zsh completions (generated from the command definitions by `strata docs`). Relocatable: the binary finds
# its scripts in ../share/strata/scripts beside itself (cli/python_script.h), so the prefix and
# the source tree may move.
add_custom_command(TARGET strata POST_BUILD
  COMMAND ${CMAKE_COMMAND} -DSTRATA=$<TARGET_FILE:strata> -DOUT=${CMAKE_BINARY_DIR}/share
          -P ${CMAKE_SOURCE_DIR}/cmake/CommandDocs.cmake
  COMMENT "The man page and shell completions (strata docs)")
install(TARGETS strata strata-view RUNTIME DESTINATION bin)
install(FILES ${CMAKE_BINARY_DIR}/share/man/man1/strata.1 DESTINATION share/man/man1)
install(FILES ${CMAKE_BINARY_DIR}/share/bash-completion/completions/strata
        DESTINATION share/bash-completion/completions)
install(FILES ${CMAKE_BINARY_DIR}/share/zsh/site-functions/_strata DESTINATION share/zsh/site-functions)
install(FILES scripts/plot-mc.py scripts/study-report.py DESTINATION share/strata/scripts)
install(FILES README.md DESTINATION share/doc/strata)
install(DIRECTORY docs/ DESTINATION share/doc/strata/docs)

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
if(STRATA_BUILD_PYTHON)
  # pybind11's own FindPythonLibsNew reads PYTHON_EXECUTABLE.
  set(PYTHON_EXECUTABLE "${STRATA_PYTHON}")
  find_package(pybind11 CONFIG QUIET)
  if(pybind11_FOUND)
    add_subdirectory(python)
  else()
    message(STATUS "pybind11 not found (Debian: pybind11-dev python3-dev): no Python module")
  endif()
endif()
