# Native build of the Pendula core: the library, its GoogleTest suite and the benchmark.
# The WASM build is build-wasm.sh (emscripten); both use the same sources and float semantics.
cmake_minimum_required(VERSION 3.16)
project(pendula CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

# Same float semantics as the WASM build: no contraction into FMA, no fast-math, IEEE SSE2.
set(PENDULA_FLAGS -ffp-contract=off -fno-fast-math -fno-math-errno -fno-exceptions -fno-rtti
    -Wall -Wextra -Wpedantic)
# GCC's vectorisers emit fused multiply-adds when the target has FMA (-mfma, -march=native), even
# under -ffp-contract=off (issue 16: the hash changed with GCC 12 and -mfma): keep them out, so that
# any target flags give the same bits as the WASM build.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  list(APPEND PENDULA_FLAGS -fno-tree-slp-vectorize)
endif()

set(PENDULA_SOURCES src/support.cc src/spring.cc src/tree.cc src/step.cc src/settle.cc src/wind.cc src/cloth.cc src/snapshot.cc src/collide.cc src/c_api.cc)
add_library(pendula STATIC ${PENDULA_SOURCES})
target_include_directories(pendula PUBLIC include PRIVATE src)
target_compile_options(pendula PRIVATE ${PENDULA_FLAGS})

option(PENDULA_TESTS "Build the GoogleTest suite" ON)
if(PENDULA_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  file(GLOB PENDULA_TEST_SOURCES CONFIGURE_DEPENDS tests/*_test.cc)
  add_executable(pendula_tests ${PENDULA_TEST_SOURCES})
  target_include_directories(pendula_tests PRIVATE src)
  # Tests use exceptions-free gtest assertions only; they keep the core's float semantics.
  target_compile_options(pendula_tests PRIVATE -ffp-contract=off -fno-fast-math)
  target_compile_definitions(pendula_tests PRIVATE
    PENDULA_GOLDEN_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../tests/golden")
  target_link_libraries(pendula_tests PRIVATE pendula GTest::gtest GTest::gtest_main)
  include(GoogleTest)
  gtest_discover_tests(pendula_tests)
endif()

# Native side of the shared benchmark (tests/bench/SCENES.md): replays a scene file, prints JSON.
#   cmake -S wasm -B build/bench -DPENDULA_TESTS=OFF && cmake --build build/bench --target pendula_bench
option(PENDULA_BENCH "Build the native benchmark" ON)
if(PENDULA_BENCH)
  add_executable(pendula_bench bench/bench.cc)
  target_compile_options(pendula_bench PRIVATE -O3 ${PENDULA_FLAGS})
  target_link_libraries(pendula_bench PRIVATE pendula)
  # How whole trees settle, amplify and converge (the README's "Trees that settle on time").
  add_executable(pendula_composition bench/composition.cc)
  target_compile_options(pendula_composition PRIVATE -O2 ${PENDULA_FLAGS})
  target_link_libraries(pendula_composition PRIVATE pendula)
endif()

# libFuzzer target over the C ABI, with AddressSanitizer and UndefinedBehaviorSanitizer (clang):
#   cmake -S wasm -B build/fuzz -DCMAKE_CXX_COMPILER=clang++-14 -DPENDULA_FUZZ=ON -DPENDULA_TESTS=OFF
option(PENDULA_FUZZ "Build the libFuzzer target (clang)" OFF)
if(PENDULA_FUZZ)
  set(PENDULA_SAN -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all -g -O1)
  add_executable(pendula_fuzz fuzz/fuzz_api.cc ${PENDULA_SOURCES})
  target_include_directories(pendula_fuzz PRIVATE include src)
  target_compile_options(pendula_fuzz PRIVATE ${PENDULA_SAN} -ffp-contract=off -fno-exceptions -fno-rtti)
  target_link_options(pendula_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
endif()
