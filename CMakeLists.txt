cmake_minimum_required(VERSION 3.22)
project(nonobtuse VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(NONOBTUSE_BUILD_TESTS "Build the test suite" ON)
option(NONOBTUSE_BUILD_BENCH "Build the benchmarks" ON)
option(NONOBTUSE_WERROR "Treat warnings as errors" OFF)

if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Asan: address + undefined-behaviour sanitizers over the whole tree. g++ 12's
# -Wmaybe-uninitialized misfires at -O1 with the sanitizers inside libstdc++
# (std::regex via cpp-httplib, std::construct_at): off in this build type only.
set(CMAKE_CXX_FLAGS_ASAN "-O1 -g -fno-omit-frame-pointer -fsanitize=address,undefined -fno-sanitize-recover=undefined -Wno-maybe-uninitialized"
    CACHE STRING "" FORCE)
set(CMAKE_EXE_LINKER_FLAGS_ASAN "-fsanitize=address,undefined" CACHE STRING "" FORCE)
set(CMAKE_SHARED_LINKER_FLAGS_ASAN "-fsanitize=address,undefined" CACHE STRING "" FORCE)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

add_compile_options(-Wall -Wextra)
if(NONOBTUSE_WERROR)
  add_compile_options(-Werror)
endif()

find_package(OpenMesh REQUIRED)
find_package(draco REQUIRED)
find_package(meshoptimizer 0.18 REQUIRED)  # EXT/KHR_meshopt_compression decoding
find_package(nlohmann_json 3.10 REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)

add_subdirectory(core)
add_subdirectory(proto)
add_subdirectory(cli)

if(NONOBTUSE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(NONOBTUSE_BUILD_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  endif()
endif()

# The HTTP service (build/bin/nonobtuse-server).
add_subdirectory(server)
