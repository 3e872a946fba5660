# libFuzzer harness for the scene loader (top-level option STRATA_BUILD_FUZZ; clang only):
#   CXX=clang++ cmake -S . -B build-fuzz -DSTRATA_BUILD_FUZZ=ON -DSTRATA_BUILD_TESTS=OFF \
#     -DSTRATA_BUILD_BENCH=OFF -DCMAKE_CXX_FLAGS='-fsanitize=address,undefined'
# scripts/fuzz-smoke.sh builds it in the sanitizer build it shares with the unit tests
# (scripts/sanitizer-build.sh) and runs it.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "STRATA_BUILD_FUZZ needs clang for libFuzzer: configure with CXX=clang++")
endif()

# Coverage feedback from the code under test, not only from the harness: libFuzzer's
# instrumentation for the library files the loader runs (measured with -print_coverage=1): scene/,
# textures/, the image decoders, the sampler registry's checks. Not for the rest of strata_lib,
# which loadScene never reaches: instrumented, the renderer's loops run 10-20 % slower, and
# they are what the unit tests spend their time in when scripts/sanitizer-tests.sh runs them from
# this build. The per-file option keeps these files out of a unity build (STRATA_UNITY_LIB).
set(STRATA_FUZZED_SOURCES ${STRATA_SOURCES})
list(FILTER STRATA_FUZZED_SOURCES INCLUDE REGEX
     "/(scene|textures)/[^/]*\\.cpp$|/image/(exr|stb_codecs)\\.cpp$|/samplers/registry\\.cpp$")
set_source_files_properties(${STRATA_FUZZED_SOURCES} DIRECTORY "${CMAKE_SOURCE_DIR}"
                            PROPERTIES COMPILE_OPTIONS -fsanitize=fuzzer-no-link)

add_executable(fuzz_scene fuzz_scene.cpp tinyobj_impl.cpp)
target_link_libraries(fuzz_scene PRIVATE strata_lib tinyobjloader::tinyobjloader)
target_compile_options(fuzz_scene PRIVATE -fsanitize=fuzzer)
target_link_options(fuzz_scene PRIVATE -fsanitize=fuzzer)
