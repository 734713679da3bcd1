cmake_minimum_required(VERSION 3.25)
project(kolsky VERSION 0.1.0 LANGUAGES CXX C)

# Release by default; the sanitizer build is a separate build directory (see .ci/run).
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(KOLSKY_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(KOLSKY_BUILD_TESTS "Build the GoogleTest suite" ON)
option(KOLSKY_BUILD_BENCHMARKS "Build the Google Benchmark targets" ON)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(KolskyDependencies)
include(KolskyHelpers)

add_subdirectory(data)
add_subdirectory(bar)
add_subdirectory(solver)
add_subdirectory(dic)
add_subdirectory(calibrate)
add_subdirectory(pipelines)

if(KOLSKY_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(KOLSKY_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
