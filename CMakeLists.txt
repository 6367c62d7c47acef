cmake_minimum_required(VERSION 3.25)
project(stemdem VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(STEMDEM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(STEMDEM_BUILD_TESTS "Build the tests" ON)
option(STEMDEM_BUILD_BENCH "Build the benchmarks" ON)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

# Warnings and code generation for every stemdem target. -fno-math-errno lets sqrt inline (no
# errno to set); results are unchanged.
add_library(stemdem_flags INTERFACE)
target_compile_options(stemdem_flags INTERFACE -fno-math-errno)
target_compile_options(stemdem_flags INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
  -Wno-sign-conversion -Wnon-virtual-dtor -Wold-style-cast -Wcast-align -Woverloaded-virtual)
if(STEMDEM_SANITIZE)
  target_compile_options(stemdem_flags INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
    -fno-sanitize-recover=undefined)
  target_link_options(stemdem_flags INTERFACE -fsanitize=address,undefined)
endif()

# Git revision for the run manifest / summary.json; empty outside a checkout.
execute_process(COMMAND git rev-parse --short HEAD WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
  OUTPUT_VARIABLE STEMDEM_GIT_REVISION OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
configure_file(src/core/version.hpp.in ${CMAKE_BINARY_DIR}/generated/core/version.hpp @ONLY)

add_subdirectory(src)
if(STEMDEM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(STEMDEM_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
