find_package(GTest REQUIRED)
include(GoogleTest)

# Unit tests live beside the code they test (src/strata/**/NAME_test.cpp); the support code
# (the shared χ² helper, small test scenes) is here in tests/.
file(GLOB_RECURSE STRATA_TEST_SOURCES CONFIGURE_DEPENDS "${CMAKE_SOURCE_DIR}/src/strata/*_test.cpp"
     "${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp")
add_executable(strata_tests ${STRATA_TEST_SOURCES} support/chi2.cpp support/stats.cpp support/render.cpp
               support/sky.cpp support/analytic_lights.cpp)
target_include_directories(strata_tests PRIVATE "${CMAKE_SOURCE_DIR}")
target_link_libraries(strata_tests PRIVATE strata_lib strata_view_lib GTest::gtest_main fmt::fmt
                      nlohmann_json::nlohmann_json ZLIB::ZLIB)  # ZLIB: the PLY test gzips its input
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
# Path guiding trains on the whole render's first samples: a sample range is refused (exit 2, the
# reason), not rendered unguided under metadata that says guided.
add_test(NAME cli.guiding_refuses_a_sample_range
         COMMAND sh -c "out=$($<TARGET_FILE:strata> render cornell-box --size 8 --spp 2 --guiding --sample-range 0:1 -o \"$(mktemp -d)/x.exr\" 2>&1); test $? -eq 2 && echo \"$out\" | grep -q 'cannot take --sample-range'")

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

# Without a display, `strata view` says so in one line and exits 2.
add_test(NAME cli.view_without_display_exits_2
         COMMAND sh -c "out=$(env -u DISPLAY -u WAYLAND_DISPLAY $<TARGET_FILE:strata> view cornell-box 2>&1); code=$?; echo \"$out\"; test $code -eq 2 && test $(echo \"$out\" | wc -l) -eq 1 && echo \"$out\" | grep -q '^strata: error: strata view: no display'")

# strata itself links no display library (the lead's rule for issue 26): only strata-view does.
add_test(NAME house.strata_links_no_display
         COMMAND sh -c "ldd $<TARGET_FILE:strata> | grep -iE 'sdl|x11|wayland|xcb' && exit 1; ldd $<TARGET_FILE:strata-view> | grep -q libSDL2")

# `strata view` in a real window under Xvfb (tests/view-test.py): after N spp the window's pixels
# (read from the X server) are exactly `strata render --spp N`'s PNG, before and after a technique
# key and in split view; the save key writes render's EXR and PNG; relMSE against the same render
# is 0; Ctrl-C exits 130, closing the window 0. Skipped (77) only where Xvfb is not installed.
foreach(case switches reference)
  add_test(NAME view.${case}
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/view-test.py
                   $<TARGET_FILE:strata> ${case} ${CMAKE_CURRENT_BINARY_DIR}/view-${case})
  set_tests_properties(view.${case} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
endforeach()
