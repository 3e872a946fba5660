# libFuzzer harness for the scene loader (top-level option STRATA_BUILD_FUZZ; clang only):
#   CXX=clang++ cmake -S . -B build-fuzz -DSTRATA_BUILD_FUZZ=ON -DSTRATA_BUILD_TESTS=OFF \
#     -DSTRATA_BUILD_BENCH=OFF -DCMAKE_CXX_FLAGS='-fsanitize=address,undefined'
# scripts/fuzz-smoke.sh does this and runs it.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "STRATA_BUILD_FUZZ needs clang for libFuzzer: configure with CXX=clang++")
endif()

# Coverage feedback from the code under test, not only from the harness. The rest of strata_lib
# gets it too, which is harmless in a build dedicated to fuzzing.
target_compile_options(strata_lib PRIVATE -fsanitize=fuzzer-no-link)

add_executable(fuzz_scene fuzz_scene.cpp tinyobj_impl.cpp)
target_link_libraries(fuzz_scene PRIVATE strata_lib tinyobjloader::tinyobjloader)
target_compile_options(fuzz_scene PRIVATE -fsanitize=fuzzer)
target_link_options(fuzz_scene PRIVATE -fsanitize=fuzzer)
