cmake_minimum_required(VERSION 3.25)
project(stemdem VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(STEMDEM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(STEMDEM_BUILD_TESTS "Build the tests" ON)
option(STEMDEM_BUILD_BENCH "Build the benchmarks" ON)

# The Python module (src/python, docs/python.md): AUTO builds it when Debian's pybind11 and the
# headers of /usr/bin/python3 are found, ON requires them, OFF leaves it out. Not under the
# sanitizers: an ASan-built module cannot be loaded into Debian's python3.
set(STEMDEM_PYTHON AUTO CACHE STRING "Build the Python module: AUTO, ON or OFF")
set_property(CACHE STEMDEM_PYTHON PROPERTY STRINGS AUTO ON OFF)
string(TOUPPER "${STEMDEM_PYTHON}" stemdem_python_choice)
set(STEMDEM_HAVE_PYTHON OFF)
if(NOT stemdem_python_choice MATCHES "^(AUTO|ON|OFF)$")
  message(FATAL_ERROR "STEMDEM_PYTHON is '${STEMDEM_PYTHON}', expected AUTO, ON or OFF")
elseif(stemdem_python_choice STREQUAL "ON" OR (stemdem_python_choice STREQUAL "AUTO" AND NOT STEMDEM_SANITIZE))
  set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Debian's Python, which the module is built for")
  set(PYBIND11_FINDPYTHON ON)
  if(stemdem_python_choice STREQUAL "ON")
    find_package(Python 3 REQUIRED COMPONENTS Interpreter Development.Module)
    find_package(pybind11 2.6 CONFIG REQUIRED)
  else()
    find_package(Python 3 COMPONENTS Interpreter Development.Module)
    if(Python_FOUND)
      find_package(pybind11 2.6 CONFIG)
    endif()
  endif()
  if(Python_FOUND AND pybind11_FOUND)
    set(STEMDEM_HAVE_PYTHON ON)
    # The module links the static libraries of every module into a shared object.
    set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  endif()
endif()
message(STATUS "stemdem: Python module ${STEMDEM_HAVE_PYTHON} (STEMDEM_PYTHON=${STEMDEM_PYTHON})")

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

# Warnings and code generation for every stemdem target. -fno-math-errno lets sqrt inline (no
# errno to set); results are unchanged.
add_library(stemdem_flags INTERFACE)
target_compile_options(stemdem_flags INTERFACE -fno-math-errno)
# Position-independent code (for the Python module) lets calls to global functions be
# interposed, which stops their inlining; nothing here is interposed.
if(CMAKE_POSITION_INDEPENDENT_CODE)
  target_compile_options(stemdem_flags INTERFACE -fno-semantic-interposition)
endif()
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
