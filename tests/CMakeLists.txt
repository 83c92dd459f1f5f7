find_package(GTest REQUIRED)
include(GoogleTest)

# Tests find the project's ships/ and tests/data/ through the source tree, never
# through the build directory.
function(nomoto_test name label)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE nomoto GTest::gtest_main nlohmann_json::nlohmann_json ${ARGN})
  target_compile_definitions(${name} PRIVATE
    NOMOTO_SHIPS_DIR="${PROJECT_SOURCE_DIR}/ships"
    NOMOTO_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
    NOMOTO_CLI="$<TARGET_FILE:nomoto_cli>")
  gtest_discover_tests(${name} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60)
endfunction()

nomoto_test(model_test unit)
nomoto_test(csv_test unit)
nomoto_test(ship_test unit)
nomoto_test(gear_test unit)
nomoto_test(laws_test unit)
nomoto_test(sim_test unit)
nomoto_test(cli_test unit nomoto_lcm)
nomoto_test(fit_test unit)
nomoto_test(least_squares_test unit)
nomoto_test(parallel_test unit)
nomoto_test(core_test unit)
nomoto_test(rule_test unit)
nomoto_test(inbox_test unit nomoto_lcm)
nomoto_test(signing_test unit nomoto_lcm)
nomoto_test(signed_log_test unit nomoto_lcm)
nomoto_test(delivery_filter_test unit nomoto_lcm)
nomoto_test(small_vector_ops_test unit SUNDIALS::cvodes)
nomoto_test(nmea_command_test unit nomoto_lcm)
nomoto_test(compare_test unit)
nomoto_test(seaway_test unit)
nomoto_test(stability_test unit)
nomoto_test(imo_test unit)
nomoto_test(tune_test unit)
nomoto_test(nmea_test unit)
# Seeded mutation fuzzing of the readers (scripts/fuzz: 10^6 inputs each under sanitizers).
nomoto_test(fuzz_test unit nomoto_lcm)
# Issue 38: readers that never crash, flawed data flagged, one numeric option parser (CLI and processes).
nomoto_test(readers_test unit nomoto_lcm)
add_dependencies(readers_test nomoto_cli nomoto-ship nomoto-gear nomoto-pilot nomoto-record nomoto-nmea)
# First contact, second pass (issue 39): processes, output paths, words, warnings, Ctrl-C.
nomoto_test(cli_outputs_test unit nomoto_cli_common)
nomoto_test(cli_words_test unit)
nomoto_test(cli_interrupt_test unit)
nomoto_test(report_words_test unit)
# The watch (issue 41): its threshold, the run's --param-at, its refusals; the
# changes it names on generated runs (hidden_watch_test).
nomoto_test(watch_test unit)
add_dependencies(watch_test nomoto_cli)
nomoto_test(paper_nomoto_test paper)
nomoto_test(paper_zigzag_test paper)
nomoto_test(paper_frequency_test paper)
nomoto_test(paper_fujino_test paper)

# Integration: real processes over real LCM, each test in its own private
# network namespace (scripts/netns-run, used by ctest as the launcher).
function(nomoto_lcm_test name)
  add_executable(${name} ${name}.cpp)
  add_dependencies(${name} nomoto_cli nomoto-ship nomoto-gear nomoto-pilot nomoto-record)
  target_link_libraries(${name} PRIVATE nomoto_lcm GTest::gtest_main nlohmann_json::nlohmann_json)
  target_compile_definitions(${name} PRIVATE
    NOMOTO_SHIPS_DIR="${PROJECT_SOURCE_DIR}/ships"
    NOMOTO_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
    NOMOTO_BIN_DIR="$<TARGET_FILE_DIR:nomoto_cli>")
  set_target_properties(${name} PROPERTIES CROSSCOMPILING_EMULATOR ${PROJECT_SOURCE_DIR}/scripts/netns-run)
  gtest_discover_tests(${name} PROPERTIES LABELS integration TIMEOUT 180 DISCOVERY_TIMEOUT 60)
endfunction()
# (one binary per theme, sharing tests/lcm_harness.hpp)
foreach(theme loop restart trust nmea signed)
  nomoto_lcm_test(integration_${theme}_test)
endforeach()
add_dependencies(integration_nmea_test nomoto-nmea)
target_compile_definitions(integration_nmea_test PRIVATE NOMOTO_TESTS_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(integration_nmea_test PRIVATE nomoto_ident)  # (the round trip's fits)
add_dependencies(integration_loop_test nomoto_example_wave_yaw)
target_compile_definitions(integration_loop_test PRIVATE NOMOTO_WAVE_PLUGIN="$<TARGET_FILE:nomoto_example_wave_yaw>")
# LCM logs written and read in process (no network): a unit test.
add_executable(lcm_log_test lcm_log_test.cpp)
target_link_libraries(lcm_log_test PRIVATE nomoto_lcm GTest::gtest_main)
gtest_discover_tests(lcm_log_test PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
# Parity: lockstep over LCM equals the in-process CSV (one namespace per case).
nomoto_lcm_test(parity_test)

# The README runs as written (LCM commands inside scripts/netns-run).
# The README's table of verbs is the set `nomoto --help` lists.
add_test(NAME cli.verbs_agree_with_readme
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/verbs_test.sh $<TARGET_FILE:nomoto_cli> ${PROJECT_SOURCE_DIR}/README.md)
set_tests_properties(cli.verbs_agree_with_readme PROPERTIES LABELS unit)

# The structure's limits (docs/architecture.md): no file over 450 lines in
# src/ or apps/, at most three functions over 100 lines, each saying why.
add_test(NAME build.structure_within_its_limits
         COMMAND python3 ${PROJECT_SOURCE_DIR}/scripts/code-stats --check 3 ${PROJECT_SOURCE_DIR})
set_tests_properties(build.structure_within_its_limits PROPERTIES LABELS unit)

# The loop's processes link neither the fit nor the diagnosis.
add_test(NAME build.processes_link_neither_fit_nor_diagnosis
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/layering_test.sh $<TARGET_FILE_DIR:nomoto_cli>)
set_tests_properties(build.processes_link_neither_fit_nor_diagnosis PROPERTIES LABELS unit)

# scripts/demo builds all that `cmake --install` takes from the build tree (issue 39).
add_test(NAME demo.builds_what_the_install_takes
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/demo_targets_test.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR})
set_tests_properties(demo.builds_what_the_install_takes PROPERTIES LABELS unit)

# scripts/setup announces its steps, their times and its total (issue 39).
add_test(NAME setup.announces_its_steps_and_times
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/setup_test.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR})
set_tests_properties(setup.announces_its_steps_and_times PROPERTIES LABELS unit)

add_test(NAME readme.commands_run_as_written
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/readme_test.sh ${PROJECT_SOURCE_DIR} $<TARGET_FILE_DIR:nomoto_cli>)
set_tests_properties(readme.commands_run_as_written PROPERTIES LABELS integration TIMEOUT 600)

# The tools LCM users already have: lcm-spy (scripts/spy, under Xvfb) and
# LCM's Python log reader with our generated types (examples/python).
add_test(NAME tools.spy
         COMMAND ${PROJECT_SOURCE_DIR}/scripts/netns-run ${CMAKE_CURRENT_SOURCE_DIR}/tools_test.sh spy
                 ${PROJECT_SOURCE_DIR} $<TARGET_FILE_DIR:nomoto_cli>)
# outside the namespace: scripts/python-env fetches PyPI's lcm into the venv once
add_test(NAME tools.python
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tools_test.sh python ${PROJECT_SOURCE_DIR} $<TARGET_FILE_DIR:nomoto_cli>)
set_tests_properties(tools.spy tools.python PROPERTIES LABELS integration TIMEOUT 300)
# a real Signal K server (npm, scripts/setup) reports a lockstep run fed by nomoto-nmea
add_test(NAME SignalK.ReportsALockstepRunFromTheBridge
         COMMAND ${PROJECT_SOURCE_DIR}/scripts/netns-run ${CMAKE_CURRENT_SOURCE_DIR}/signalk_test.sh
                 ${PROJECT_SOURCE_DIR} $<TARGET_FILE_DIR:nomoto_cli>)
set_tests_properties(SignalK.ReportsALockstepRunFromTheBridge PROPERTIES LABELS integration TIMEOUT 300)
# gpsd (Debian, scripts/setup) takes the bridge's position, course, speed and heading; gpspipe reads them back
add_test(NAME Gpsd.TakesTheBridgesSentences
         COMMAND ${PROJECT_SOURCE_DIR}/scripts/netns-run ${CMAKE_CURRENT_SOURCE_DIR}/gpsd_test.sh
                 ${PROJECT_SOURCE_DIR} $<TARGET_FILE_DIR:nomoto_cli>)
set_tests_properties(Gpsd.TakesTheBridgesSentences PROPERTIES LABELS integration TIMEOUT 300)
# pynmea2 (PyPI, in scripts/python-env's venv) reads every sentence nomoto writes
add_test(NAME NmeaPynmea2.ReadsEverySentenceNomotoWrites
         COMMAND sh -c "exec \"$(${PROJECT_SOURCE_DIR}/scripts/python-env)\" ${CMAKE_CURRENT_SOURCE_DIR}/nmea_pynmea2_test.py $<TARGET_FILE:nomoto_cli> ${PROJECT_SOURCE_DIR}/ships/nomoto_freighter.toml")
set_tests_properties(NmeaPynmea2.ReadsEverySentenceNomotoWrites PROPERTIES LABELS unit TIMEOUT 300
                     ENVIRONMENT "BUILD_DIR=${PROJECT_BINARY_DIR}")

# find_package(nomoto) from an installed tree works for a downstream project.
add_test(NAME install.find_package_downstream
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/downstream/check.sh ${PROJECT_BINARY_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/downstream)
set_tests_properties(install.find_package_downstream PROPERTIES LABELS unit TIMEOUT 300)

# Diagnosis of campaigns with a hidden effect: our simulator's (seeded) and a
# different simulator's (tests/data/hidden_other_simulator).
nomoto_test(hidden_test hidden)
nomoto_test(hidden_zigzag_helm_test hidden)
nomoto_test(hidden_conventions_test hidden)
nomoto_test(hidden_periodic_test hidden)
nomoto_test(hidden_verdict_test hidden)
nomoto_test(hidden_sensor_test hidden)
nomoto_test(hidden_lookalike_test hidden)
nomoto_test(hidden_backlash_test hidden)
nomoto_test(hidden_watch_test hidden)
add_dependencies(hidden_watch_test nomoto_cli)
add_dependencies(hidden_test nomoto_example_wave_yaw)
target_compile_definitions(hidden_test PRIVATE NOMOTO_WAVE_PLUGIN="$<TARGET_FILE:nomoto_example_wave_yaw>")
set_tests_properties(${hidden_test_TESTS} PROPERTIES TIMEOUT 300)
# The report renders in headless Chromium and every plot loads.
add_test(NAME hidden.report_renders_in_chromium
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/report_test.sh $<TARGET_FILE:nomoto_cli> ${CMAKE_CURRENT_SOURCE_DIR}/data/hidden_other_simulator)
set_tests_properties(hidden.report_renders_in_chromium PROPERTIES LABELS hidden TIMEOUT 300)
# The README's plugin walk, end to end (install, build the plugin with
# find_package(nomoto), diagnose without and with it).
add_test(NAME hidden.readme_plugin_walk
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/plugin_walk_test.sh ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
set_tests_properties(hidden.readme_plugin_walk PROPERTIES LABELS hidden TIMEOUT 600)
# Plugins: the example loads, a mismatched interface and a non-plugin are refused.
add_library(nomoto_test_old_abi MODULE plugins/old_abi.cpp)
target_link_libraries(nomoto_test_old_abi PRIVATE nomoto_model)
add_library(nomoto_test_not_a_plugin MODULE plugins/not_a_plugin.cpp)
nomoto_test(plugin_test unit)
add_dependencies(plugin_test nomoto_example_wave_yaw nomoto_test_old_abi nomoto_test_not_a_plugin)
target_compile_definitions(plugin_test PRIVATE NOMOTO_WAVE_PLUGIN="$<TARGET_FILE:nomoto_example_wave_yaw>"
  NOMOTO_OLD_ABI_PLUGIN="$<TARGET_FILE:nomoto_test_old_abi>" NOMOTO_NOT_A_PLUGIN="$<TARGET_FILE:nomoto_test_not_a_plugin>")

# The Python package (python/nomoto, the extension built above) against the
# CLI, and its studies on a real Dask LocalCluster: pytest in the venv of
# scripts/python-env, importing the build's package.
if(TARGET _nomoto)
  add_test(NAME Python.PackageAgreesWithTheCliAndStudiesRunOnDask
           COMMAND sh -c "exec \"$(${PROJECT_SOURCE_DIR}/scripts/python-env)\" -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python")
  set_tests_properties(Python.PackageAgreesWithTheCliAndStudiesRunOnDask PROPERTIES LABELS python TIMEOUT 600
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;NOMOTO_CLI=$<TARGET_FILE:nomoto_cli>")
endif()
