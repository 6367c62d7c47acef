find_package(GTest REQUIRED)
include(GoogleTest)

# One test file per source file (tests/test_<source>.cpp).
function(stemdem_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE stemdem_validation stemdem_campaign stemdem_io GTest::gtest_main GTest::gmock stemdem_flags)
  target_compile_definitions(${name} PRIVATE STEMDEM_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    STEMDEM_BINARY="$<TARGET_FILE:stemdem>")
  add_dependencies(${name} stemdem)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

stemdem_test(test_piecewise_linear)
stemdem_test(test_archive)
stemdem_test(test_energy_terms)
stemdem_test(test_history_table)
stemdem_test(test_recorders)
stemdem_test(test_run_folder)
stemdem_test(test_names)
stemdem_test(test_parse)
stemdem_test(test_trilinear)
stemdem_test(test_anchor)
stemdem_test(test_structures)
stemdem_test(test_stem_impacts)
stemdem_test(test_bond)
stemdem_test(test_tangent)
stemdem_test(test_equilibrium)
stemdem_test(test_model)
stemdem_test(test_step)
stemdem_test(test_step_profile)
stemdem_test(test_timestep)
stemdem_test(test_validation)
stemdem_test(test_rock_cases)
# Command line, examples, compile, outputs and runner
stemdem_test(test_compile)
stemdem_test(test_sanity)
stemdem_test(test_runner)
stemdem_test(test_modes)
stemdem_test(test_verdict)
stemdem_test(test_verdict_line)
stemdem_test(test_outputs)
stemdem_test(test_examples)
stemdem_test(test_cli)
stemdem_test(test_common)
stemdem_test(test_csv)
target_sources(test_common PRIVATE ${CMAKE_SOURCE_DIR}/src/cli/common.cpp)  # the executable's own sources
# Checkpoints, resume, signals, the run manifest, determinism
stemdem_test(test_checkpoint)
# ParaView output (read back with tinyxml2), the per-bond record, the figures (stemdem plot)
find_package(tinyxml2 CONFIG REQUIRED)
stemdem_test(test_vtk)
stemdem_test(test_mode_outputs)
target_link_libraries(test_vtk PRIVATE tinyxml2::tinyxml2)
stemdem_test(test_bond_history)
stemdem_test(test_plot)
stemdem_test(test_contact)
stemdem_test(test_contact_law)
stemdem_test(test_clump)
# Experiment files and measured curves (calibration)
stemdem_test(test_experiment)
target_link_libraries(test_experiment PRIVATE stemdem_calibration)
# Mutation fuzzing of every reader of user files (issue 15 §6; STEMDEM_FUZZ_ITERATIONS for longer)
stemdem_test(test_fuzz_readers)
target_link_libraries(test_fuzz_readers PRIVATE stemdem_calibration)
# The ParaView files read by VTK's own readers (python3-vtk9: the readers ParaView uses); felled_logs_stop has anchors.pvd
foreach(example drop_weight_impact press_three_point rockfall/clump_on_terrain rockfall/felled_logs_stop)
  string(REPLACE "/" "_" test_name ${example})
  add_test(NAME ParaView.VtkReadsTheSeriesOf_${test_name}
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_paraview.py $<TARGET_FILE:stemdem>
            ${CMAKE_SOURCE_DIR}/examples/${example}.toml)
  set_tests_properties(ParaView.VtkReadsTheSeriesOf_${test_name} PROPERTIES TIMEOUT 300)
endforeach()
# Calibration: the scenario writer, the loading path, the misfit, the round trip, the command
stemdem_test(test_write)
stemdem_test(test_layout)
stemdem_test(test_settle)
stemdem_test(test_calibrate)
target_link_libraries(test_calibrate PRIVATE stemdem_calibration)
stemdem_test(test_parameters)
target_link_libraries(test_parameters PRIVATE stemdem_calibration)
# Every example's outputs, byte for byte, against tests/output_hashes.txt (scripts/output_hashes.py;
# regenerate the list with --update only when an issue asks for changed outputs).
# The sanitizer build skips them: the bytes are the release build's to keep, and the rockfall
# examples take minutes each under ASan (the default-run tests still run them there).
if(NOT STEMDEM_SANITIZE)
  add_test(NAME OutputHashes.Examples
    COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/scripts/output_hashes.py $<TARGET_FILE:stemdem> --skip-calibration)
  set_tests_properties(OutputHashes.Examples PROPERTIES TIMEOUT 600)
  foreach(experiment spruce_drop_weight spruce_three_point)  # two tests: they run in parallel
    add_test(NAME OutputHashes.Calibration_${experiment}
      COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/scripts/output_hashes.py $<TARGET_FILE:stemdem>
              --only calibration/${experiment})
    set_tests_properties(OutputHashes.Calibration_${experiment} PROPERTIES TIMEOUT 600)
  endforeach()
endif()
# The module layering (src/CMakeLists.txt): no include against the declared order, and each
# module's whole archive links with its declared dependencies alone (a build error otherwise).
add_test(NAME Layers.IncludesFollowTheModuleOrder
  COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/scripts/check_layers.py ${CMAKE_SOURCE_DIR})
foreach(module core physics scenario run io validation calibration campaign)
  add_executable(link_check_${module} link_check.cpp)
  target_link_libraries(link_check_${module} PRIVATE "$<LINK_LIBRARY:WHOLE_ARCHIVE,stemdem_${module}>" stemdem_flags)
endforeach()
# The campaign statistics: Wilson intervals, type-7 quantiles, summaries, Spearman's rho
stemdem_test(test_statistics)
# The height-grid terrain and the closest point on a triangle
stemdem_test(test_terrain)
stemdem_test(test_contact_geometry)
# The ESRI ASCII grid reader, and the example terrain as its generator writes it
stemdem_test(test_esri_grid)
add_test(NAME Examples.RockfallTerrainIsReproducible
  COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/scripts/make_terrain.py --check)
# Campaign sampling: seeds, distributions, Latin hypercube, grid
stemdem_test(test_sampling)
stemdem_test(test_campaign)
stemdem_test(test_overrides)
stemdem_test(test_record)
stemdem_test(test_prepare)
stemdem_test(test_campaign_report)
stemdem_test(test_ledger)
stemdem_test(test_campaign_parse)
# Campaigns: the worker threads, and the MPI transport across real ranks (only in an MPI build;
# the variables come from find_package(MPI) in src/CMakeLists.txt). OpenMPI refuses to run as
# root (CI) unless told; --oversubscribe as the ranks outnumber the cores.
stemdem_test(test_execute)
stemdem_test(test_mpi)
if(STEMDEM_HAVE_MPI)
  add_executable(mpi_dispatch_check mpi_dispatch_check.cpp)
  target_link_libraries(mpi_dispatch_check PRIVATE stemdem_campaign stemdem_flags)
  foreach(run "3;1;ok" "2;2;ok" "3;2;run_one_throws" "3;2;on_record_throws")
    list(GET run 0 ranks)
    list(GET run 1 jobs)
    list(GET run 2 mode)
    set(name MpiDispatch.Ranks${ranks}Jobs${jobs}_${mode})
    add_test(NAME ${name}
      COMMAND ${MPIEXEC_EXECUTABLE} --oversubscribe ${MPIEXEC_NUMPROC_FLAG} ${ranks}
              ${MPIEXEC_PREFLAGS} $<TARGET_FILE:mpi_dispatch_check> ${MPIEXEC_POSTFLAGS} ${jobs} ${mode})
    set_tests_properties(${name} PROPERTIES TIMEOUT 120
      ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
    # LeakSanitizer reports OpenMPI's own allocations (its plugins', unloaded before the check;
    # no stemdem frame among them): leaks are not checked here, everything else is.
    if(STEMDEM_SANITIZE)
      set_property(TEST ${name} APPEND PROPERTY ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
    endif()
  endforeach()
endif()

# The Python module (docs/python.md): one ctest per file of tests/python, run by Debian's pytest
# on the module this build made, next to the command line it is compared with.
if(STEMDEM_HAVE_PYTHON)
  file(GLOB stemdem_python_tests CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/python/test_*.py)
  foreach(file ${stemdem_python_tests})
    get_filename_component(name ${file} NAME_WE)
    add_test(NAME Python.${name}
      COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${file})
    set_tests_properties(Python.${name} PROPERTIES TIMEOUT 600
      ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;STEMDEM_BINARY=$<TARGET_FILE:stemdem>;STEMDEM_SOURCE_DIR=${CMAKE_SOURCE_DIR}")
  endforeach()
  # Two threads against one: timed, so alone on the machine.
  if(TEST Python.test_threads)
    set_tests_properties(Python.test_threads PROPERTIES RUN_SERIAL TRUE)
  endif()
endif()
