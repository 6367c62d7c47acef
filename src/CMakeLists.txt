# One library per module; each depends only on the modules before it:
# core -> physics -> scenario -> run -> io -> validation -> calibration -> campaign -> cli, python
# (scripts/check_layers.py, a test, fails on an #include against these DEPS; tests/CMakeLists.txt
# links each module's whole archive with its DEPS alone, so a use of an undeclared module fails
# the build.)
function(stemdem_module name)
  cmake_parse_arguments(M "" "" "SOURCES;DEPS" ${ARGN})
  add_library(stemdem_${name} STATIC ${M_SOURCES})
  target_include_directories(stemdem_${name} PUBLIC ${CMAKE_SOURCE_DIR}/src ${CMAKE_BINARY_DIR}/generated)
  target_link_libraries(stemdem_${name} PUBLIC ${M_DEPS} PRIVATE stemdem_flags)
endfunction()

stemdem_module(core SOURCES core/error.cpp core/names.cpp core/piecewise_linear.cpp core/archive.cpp
  DEPS Eigen3::Eigen fmt::fmt)
stemdem_module(physics SOURCES physics/trilinear.cpp physics/bond.cpp physics/model.cpp
  physics/step.cpp physics/step_profile.cpp physics/timestep.cpp
  physics/contact_law.cpp physics/contact.cpp physics/terrain.cpp physics/clump.cpp
  physics/anchor.cpp physics/structures.cpp physics/stem_impacts.cpp physics/settle.cpp
  physics/tangent.cpp
  DEPS stemdem_core)
# The default scenario is the example file, embedded with the terrain grid it reads (re-run
# CMake when either changes).
file(READ ${CMAKE_SOURCE_DIR}/examples/rockfall/felled_logs_stop.toml STEMDEM_DEFAULT_SCENARIO)
file(READ ${CMAKE_SOURCE_DIR}/examples/rockfall/terrain.asc STEMDEM_DEFAULT_TERRAIN)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
  ${CMAKE_SOURCE_DIR}/examples/rockfall/felled_logs_stop.toml ${CMAKE_SOURCE_DIR}/examples/rockfall/terrain.asc)
configure_file(scenario/default_scenario.cpp.in ${CMAKE_BINARY_DIR}/generated/default_scenario.cpp @ONLY)
stemdem_module(scenario SOURCES scenario/toml_reader.cpp scenario/parse.cpp scenario/rules.cpp scenario/write.cpp scenario/compile.cpp scenario/esri_grid.cpp scenario/verdict_line.cpp scenario/layout.cpp scenario/sanity.cpp ${CMAKE_BINARY_DIR}/generated/default_scenario.cpp
  DEPS stemdem_physics tomlplusplus::tomlplusplus)
stemdem_module(run SOURCES run/runner.cpp run/recorders.cpp run/verdict.cpp run/history_table.cpp run/bond_history.cpp run/equilibrium.cpp run/modes.cpp
  DEPS stemdem_scenario)
stemdem_module(io SOURCES io/csv.cpp io/outputs.cpp io/checkpoint.cpp io/manifest.cpp io/vtk.cpp
  io/vtk_recorder.cpp io/run_folder.cpp io/mode_outputs.cpp
  DEPS stemdem_run nlohmann_json::nlohmann_json)
stemdem_module(validation SOURCES validation/cases.cpp validation/static_solve.cpp
  validation/contact_cases.cpp validation/rock_cases.cpp
  DEPS stemdem_run)
find_package(NLopt REQUIRED)
find_package(OpenMP REQUIRED)
stemdem_module(calibration SOURCES calibration/experiment.cpp calibration/parameters.cpp
  calibration/simulate.cpp calibration/misfit.cpp calibration/calibrate.cpp
  calibration/report.cpp
  DEPS stemdem_io NLopt::nlopt OpenMP::OpenMP_CXX)

# Campaigns: many runs of a scenario (docs/campaigns.md). Boost.Math for the quantiles of the
# distributions (header-only).
find_package(Boost REQUIRED)
find_package(Threads REQUIRED)
stemdem_module(campaign SOURCES campaign/record.cpp campaign/sampling.cpp campaign/statistics.cpp
  campaign/parse.cpp campaign/overrides.cpp campaign/outputs.cpp campaign/prepare.cpp campaign/ledger.cpp
  campaign/report.cpp campaign/campaign.cpp campaign/execute.cpp campaign/mpi.cpp
  DEPS stemdem_calibration Boost::headers Threads::Threads)
# MPI transport of campaigns (campaign/mpi.hpp): AUTO uses MPI when CMake finds it, ON requires
# it, OFF leaves it out (campaign/mpi.cpp then compiles to stubs that throw).
set(STEMDEM_MPI AUTO CACHE STRING "Build the MPI transport of campaigns: AUTO, ON or OFF")
set_property(CACHE STEMDEM_MPI PROPERTY STRINGS AUTO ON OFF)
string(TOUPPER "${STEMDEM_MPI}" stemdem_mpi_choice)
if(stemdem_mpi_choice STREQUAL "ON")
  find_package(MPI REQUIRED COMPONENTS CXX)
elseif(stemdem_mpi_choice STREQUAL "AUTO")
  find_package(MPI COMPONENTS CXX)
elseif(NOT stemdem_mpi_choice STREQUAL "OFF")
  message(FATAL_ERROR "STEMDEM_MPI is '${STEMDEM_MPI}', expected AUTO, ON or OFF")
endif()
if(NOT stemdem_mpi_choice STREQUAL "OFF" AND MPI_CXX_FOUND)
  set(STEMDEM_HAVE_MPI ON)
  target_link_libraries(stemdem_campaign PUBLIC MPI::MPI_CXX)
  target_compile_definitions(stemdem_campaign PUBLIC STEMDEM_HAVE_MPI=1)
  message(STATUS "stemdem: MPI transport of campaigns ON (MPI ${MPI_CXX_VERSION}, ${MPIEXEC_EXECUTABLE})")
else()
  set(STEMDEM_HAVE_MPI OFF)
  message(STATUS "stemdem: MPI transport of campaigns OFF (STEMDEM_MPI=${STEMDEM_MPI})")
endif()
set(STEMDEM_HAVE_MPI ${STEMDEM_HAVE_MPI} PARENT_SCOPE)

add_executable(stemdem cli/main.cpp cli/common.cpp cli/campaign_command.cpp)
target_link_libraries(stemdem PRIVATE stemdem_validation stemdem_calibration stemdem_campaign stemdem_io CLI11::CLI11 stemdem_flags)
set_target_properties(stemdem PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
# `stemdem plot` runs scripts/plot_run.py: next to the executable's folder, else in the source tree.
target_compile_definitions(stemdem PRIVATE STEMDEM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

# The Python module `stemdem` (docs/python.md): the package folder build/<preset>/python/stemdem/
# holds __init__.py and the compiled _stemdem, so that PYTHONPATH=build/<preset>/python imports it.
if(STEMDEM_HAVE_PYTHON)
  set(stemdem_python_dir ${CMAKE_BINARY_DIR}/python/stemdem)
  pybind11_add_module(_stemdem python/module.cpp python/convert.cpp python/interrupt.cpp
    python/scenario_binding.cpp python/run_binding.cpp python/simulation_binding.cpp
    python/studies_binding.cpp)
  target_link_libraries(_stemdem PRIVATE stemdem_validation stemdem_calibration stemdem_campaign
    stemdem_io stemdem_flags)
  set_target_properties(_stemdem PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${stemdem_python_dir})
  configure_file(python/stemdem/__init__.py ${stemdem_python_dir}/__init__.py COPYONLY)
  # Under the default prefix /usr/local this is a folder on the path of Debian's python3.
  set(STEMDEM_PYTHON_INSTALL_DIR "lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages"
      CACHE STRING "Where `cmake --install` puts the Python package, relative to the prefix")
  install(TARGETS _stemdem LIBRARY DESTINATION ${STEMDEM_PYTHON_INSTALL_DIR}/stemdem)
  install(FILES python/stemdem/__init__.py DESTINATION ${STEMDEM_PYTHON_INSTALL_DIR}/stemdem)
endif()
