find_package(GTest REQUIRED)
include(GoogleTest)

# Unit tests live beside the code they test (src/strata/**/NAME_test.cpp); the support code
# (the shared χ² helper, small test scenes) is here in tests/.
file(GLOB_RECURSE STRATA_TEST_SOURCES CONFIGURE_DEPENDS "${CMAKE_SOURCE_DIR}/src/strata/*_test.cpp"
     "${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp")
add_executable(strata_tests ${STRATA_TEST_SOURCES} support/chi2.cpp support/stats.cpp support/render.cpp
               support/sky.cpp support/analytic_lights.cpp)
target_include_directories(strata_tests PRIVATE "${CMAKE_SOURCE_DIR}")
target_link_libraries(strata_tests PRIVATE strata_lib GTest::gtest_main fmt::fmt nlohmann_json::nlohmann_json
                      ZLIB::ZLIB)  # ZLIB: the PLY test gzips its input
target_compile_definitions(strata_tests PRIVATE
  STRATA_SOURCE_DIR="${CMAKE_SOURCE_DIR}" STRATA_BINARY="$<TARGET_FILE:strata>")
add_dependencies(strata_tests strata)
# The mpirun tests (distributed/distributed_render_test.cpp) run when strata is built with MPI;
# only that file sees the launcher's path, so the others' flags stay as they are.
if(MPI_CXX_FOUND)
  set_source_files_properties(${CMAKE_SOURCE_DIR}/src/strata/distributed/distributed_render_test.cpp
    PROPERTIES COMPILE_DEFINITIONS STRATA_MPIEXEC="${MPIEXEC_EXECUTABLE}")
endif()
gtest_discover_tests(strata_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

# The real process, as a user runs it: exit codes and the one-line error.
add_test(NAME cli.version COMMAND strata --version)
set_tests_properties(cli.version PROPERTIES PASS_REGULAR_EXPRESSION "^strata [0-9]+\\.[0-9]+")
add_test(NAME cli.bad_input_exits_2
         COMMAND sh -c "$<TARGET_FILE:strata> render does-not-exist.json; test $? -eq 2")

# `make install` into a temporary prefix, which is then moved: the installed binary runs the
# plot and report scripts (`mc -o`, `study`) from beside itself, with no path of this tree in it.
add_test(NAME install.relocatable
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/install-test.sh ${CMAKE_BINARY_DIR} ${CMAKE_SOURCE_DIR})

# The generated bash completion is valid bash.
add_test(NAME docs.bash_completion_parses
         COMMAND bash -n ${CMAKE_BINARY_DIR}/share/bash-completion/completions/strata)

# The house rule of the README's Layout: no include runs from a lower floor to a higher one.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME house.no_include_runs_upward
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/scripts/check-floors.py ${CMAKE_SOURCE_DIR})
