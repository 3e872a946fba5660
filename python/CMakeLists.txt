# The Python module `strata` (issue 27): python/module.cpp (pybind11) as strata/_core beside
# strata/__init__.py in build/python, so that PYTHONPATH=build/python imports it from the build
# tree; `make install` puts the package in the prefix's dist-packages, where Debian's python3
# finds it. Built for STRATA_PYTHON (Debian's /usr/bin/python3, whose numpy and pytest the tests
# use), not for whichever python3 is first on PATH.
pybind11_add_module(strata_python MODULE NO_EXTRAS module.cpp)
set_target_properties(strata_python PROPERTIES OUTPUT_NAME _core
                      LIBRARY_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/python/strata")
target_link_libraries(strata_python PRIVATE strata_lib CLI11::CLI11)
file(MAKE_DIRECTORY "${CMAKE_BINARY_DIR}/python/strata")
file(CREATE_LINK "${CMAKE_CURRENT_SOURCE_DIR}/strata/__init__.py"
     "${CMAKE_BINARY_DIR}/python/strata/__init__.py" SYMBOLIC)

# Debian's python3 reads PREFIX/lib/python3.X/dist-packages for PREFIX /usr/local (the default).
execute_process(COMMAND "${STRATA_PYTHON}" -c "import sys; print(f'{sys.version_info[0]}.{sys.version_info[1]}')"
                OUTPUT_VARIABLE STRATA_PYTHON_VERSION OUTPUT_STRIP_TRAILING_WHITESPACE)
set(STRATA_PYTHON_DIR "lib/python${STRATA_PYTHON_VERSION}/dist-packages/strata")
install(TARGETS strata_python LIBRARY DESTINATION "${STRATA_PYTHON_DIR}")
install(FILES strata/__init__.py DESTINATION "${STRATA_PYTHON_DIR}")

if(STRATA_BUILD_TESTS)
  # One CTest test per file, so that `ctest -j` runs them side by side.
  file(GLOB STRATA_PYTHON_TESTS CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/tests/test_*.py")
  foreach(test ${STRATA_PYTHON_TESTS})
    get_filename_component(name "${test}" NAME_WE)
    add_test(NAME python.${name}
             COMMAND "${STRATA_PYTHON}" -m pytest -q -p no:cacheprovider "${test}"
             WORKING_DIRECTORY "${CMAKE_SOURCE_DIR}")
    set_tests_properties(python.${name} PROPERTIES ENVIRONMENT
      "PYTHONPATH=${CMAKE_BINARY_DIR}/python;STRATA_BINARY=$<TARGET_FILE:strata>;STRATA_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
  endforeach()
endif()
