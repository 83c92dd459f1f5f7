cmake_minimum_required(VERSION 3.25)
project(nomoto VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(NOMOTO_BUILD_TESTS "Build the tests" ON)
option(NOMOTO_BUILD_BENCH "Build the benchmarks" ON)
# scripts/build turns it on: a warning anywhere (library, CLI, tests) fails the build
option(NOMOTO_WERROR "Treat compiler warnings as errors" OFF)
option(NOMOTO_LIBFUZZER "Build the libFuzzer targets of the readers (tests/fuzz; clang, scripts/fuzz --libfuzzer)" OFF)
set(CMAKE_COMPILE_WARNING_AS_ERROR ${NOMOTO_WERROR})

include(GNUInstallDirs)
# installed binaries find the installed library
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")

# --- dependencies (Debian packages, see scripts/setup) ----------------------
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(SUNDIALS 6 REQUIRED COMPONENTS cvodes arkode)
find_package(tomlplusplus 3 REQUIRED)
find_package(CLI11 2 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
# libsodium (no CMake config in Debian): the signed loop's MAC (src/lcm/signing.cpp)
find_package(PkgConfig REQUIRED)
pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET libsodium)

# LCM 1.3.1 ships no CMake config: find the header, the library and lcm-gen.
find_path(LCM_INCLUDE_DIR lcm/lcm-cpp.hpp REQUIRED)
find_library(LCM_LIBRARY lcm REQUIRED)
find_program(LCM_GEN lcm-gen REQUIRED)

# --- the library: one target per part -----------------------------------------
# Each part sees only its own headers and those of the parts it links: the
# build tree gives part P an include root holding nothing but nomoto/P (a link
# to include/nomoto/P), and a part's include roots are those of the targets it
# links. So `#include "nomoto/io/csv.hpp"` in src/sim/ fails to compile: the
# dynamics (gear, model, pilot, sim, ident) never see files or LCM.
# docs/architecture.md draws the parts and what each may use.
#
#   core <- gear <- model <- sim <- ident <- diagnose <- report
#           gear <- pilot <- sim      ident <- analysis <- report
#                   model <- io <- lcm (with sim, pilot)
# (core: units, formatting, order statistics and interpolation, the one
# thread pool; io: the readers of recordings and ship files; report: every
# result's JSON; analysis: the loop's describing-function stability and the
# IMO manoeuvring criteria. The
# processes link lcm: neither the fit nor the diagnosis.)
set(NOMOTO_PART_ROOT ${CMAKE_CURRENT_BINARY_DIR}/parts)
set(NOMOTO_PARTS)
function(nomoto_part part)
  cmake_parse_arguments(P "" "" "SOURCES;USES;PRIVATE_LIBS" ${ARGN})
  set(root ${NOMOTO_PART_ROOT}/${part})
  file(MAKE_DIRECTORY ${root}/nomoto)
  file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR}/include/nomoto/${part} ${root}/nomoto/${part} SYMBOLIC)
  add_library(nomoto_${part} SHARED ${P_SOURCES})
  add_library(nomoto::${part} ALIAS nomoto_${part})
  set_target_properties(nomoto_${part} PROPERTIES EXPORT_NAME ${part})  # installed: nomoto::${part} too
  target_include_directories(nomoto_${part} PUBLIC
    $<BUILD_INTERFACE:${root}>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  foreach(u ${P_USES})
    target_link_libraries(nomoto_${part} PUBLIC nomoto_${u})
  endforeach()
  target_link_libraries(nomoto_${part} PRIVATE ${P_PRIVATE_LIBS})
  target_compile_options(nomoto_${part} PRIVATE -Wall -Wextra -Wpedantic)
  # an undefined symbol (a part using one it does not link) fails the link too
  # (not in the libFuzzer build: clang's sanitizer runtimes are the executable's)
  if(NOT NOMOTO_LIBFUZZER)
    target_link_options(nomoto_${part} PRIVATE -Wl,--no-undefined)
  endif()
  set(NOMOTO_PARTS ${NOMOTO_PARTS} nomoto_${part} PARENT_SCOPE)
endfunction()

nomoto_part(core PRIVATE_LIBS Threads::Threads SOURCES src/core/format.cpp src/core/stats.cpp src/core/parallel.cpp)
nomoto_part(gear USES core SOURCES src/gear/gear_params.cpp src/gear/steering_gear.cpp)
nomoto_part(model USES gear SOURCES
  src/model/effect.cpp
  src/model/suggest.cpp
  src/model/plausibility.cpp
  src/model/plugin.cpp
  src/model/effects/rudder_bias.cpp
  src/model/effects/cubic_yaw.cpp
  src/model/effects/second_order.cpp
  src/model/effects/rudder_rate_limit.cpp
  src/model/effects/sensor_delay.cpp
  src/model/effects/speed_dependence.cpp
  src/model/effects/propeller_race.cpp
  src/model/effects/nonlinear_rudder.cpp
  src/model/model.cpp
  src/model/ship.cpp
  src/model/responses.cpp
  src/model/disturbance.cpp
  src/model/derivatives.cpp)
nomoto_part(pilot USES gear SOURCES
  src/pilot/laws.cpp src/pilot/laws/hysteresis.cpp src/pilot/laws/deadband.cpp src/pilot/laws/pid.cpp
  src/pilot/law_registry.cpp src/pilot/law_spec.cpp src/pilot/programme.cpp src/pilot/autopilot.cpp)
nomoto_part(sim USES model gear pilot PRIVATE_LIBS SUNDIALS::cvodes SUNDIALS::arkode SOURCES
  src/sim/integrator.cpp src/sim/erk_integrator.cpp src/sim/small_vector_ops.cpp src/sim/ship_sim.cpp src/sim/closed_loop.cpp src/sim/sensors.cpp src/sim/keeping.cpp)
nomoto_part(ident USES model sim SOURCES
  src/ident/signal_stats.cpp src/ident/fit_data.cpp
  src/ident/norrbin.cpp src/ident/fit_problem.cpp src/ident/fit_covariance.cpp src/ident/fit_residuals.cpp src/ident/fit.cpp src/ident/zigzag.cpp src/ident/zigzag_events.cpp src/ident/frequency.cpp
  src/ident/limit_cycle.cpp src/ident/least_squares.cpp src/ident/compare.cpp src/ident/recording_check.cpp)
target_link_libraries(nomoto_ident PUBLIC Eigen3::Eigen)  # least_squares.hpp speaks Eigen
nomoto_part(diagnose USES ident SOURCES src/diagnose/ladder.cpp src/diagnose/paths.cpp src/diagnose/campaign.cpp src/diagnose/candidates.cpp src/diagnose/rule.cpp src/diagnose/verdicts.cpp src/diagnose/residuals.cpp src/diagnose/sensor_drift.cpp src/diagnose/finalists.cpp src/diagnose/side_helm.cpp)
nomoto_part(analysis USES ident sim SOURCES src/analysis/stability.cpp src/analysis/stability_report.cpp src/analysis/imo.cpp
  src/analysis/tune.cpp)
# the watch: the identified model beside the ship, a change detected and named (no files, no LCM)
nomoto_part(watch USES ident SOURCES src/watch/linear.cpp src/watch/detector.cpp src/watch/naming.cpp src/watch/watch.cpp)
nomoto_part(io USES model pilot PRIVATE_LIBS tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json SOURCES
  src/io/csv.cpp src/io/ship_file.cpp src/io/derivatives_file.cpp src/io/model_file.cpp src/io/nmea.cpp src/io/nmea_log.cpp)
nomoto_part(report USES ident diagnose analysis sim io watch SOURCES src/report/json.cpp src/report/diagnosis_json.cpp src/report/watch_json.cpp
  src/report/diagnosis_report.cpp src/report/effect_words.cpp src/report/plot.cpp)
target_link_libraries(nomoto_report PUBLIC nlohmann_json::nlohmann_json)

# The whole library for users: find_package(nomoto) + nomoto::nomoto.
add_library(nomoto INTERFACE)
add_library(nomoto::nomoto ALIAS nomoto)
target_link_libraries(nomoto INTERFACE nomoto_core nomoto_gear nomoto_model nomoto_pilot nomoto_sim nomoto_ident
                                         nomoto_diagnose nomoto_analysis nomoto_io nomoto_report nomoto_watch)

# --- LCM message types, generated at build time -----------------------------
file(GLOB NOMOTO_LCM_TYPES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/lcmtypes/*.lcm)
set(NOMOTO_LCM_GEN_DIR ${CMAKE_CURRENT_BINARY_DIR}/lcmtypes)
# lcmtypes/legacy: the types as they were before a field was added, under a
# _v1 name (LCM's fingerprint hashes the fields, not the name), so that the
# readers of recordings still read older ones; C++ only, never published.
file(GLOB NOMOTO_LCM_LEGACY_TYPES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/lcmtypes/legacy/*.lcm)
set(NOMOTO_LCM_HEADERS)
foreach(f ${NOMOTO_LCM_TYPES} ${NOMOTO_LCM_LEGACY_TYPES})
  get_filename_component(n ${f} NAME_WE)
  list(APPEND NOMOTO_LCM_HEADERS ${NOMOTO_LCM_GEN_DIR}/nomoto/${n}.hpp)
endforeach()
add_custom_command(
  OUTPUT ${NOMOTO_LCM_HEADERS}
  COMMAND ${LCM_GEN} --cpp --cpp-std c++11 --cpp-hpath ${NOMOTO_LCM_GEN_DIR} ${NOMOTO_LCM_TYPES} ${NOMOTO_LCM_LEGACY_TYPES}
  DEPENDS ${NOMOTO_LCM_TYPES} ${NOMOTO_LCM_LEGACY_TYPES}
  COMMENT "lcm-gen: C++ message types")
# the same types for Python (package `nomoto`; LCM's Python bindings are not in
# Debian: scripts/python-env installs PyPI's `lcm` into a venv)
set(NOMOTO_LCM_PY)
foreach(f ${NOMOTO_LCM_TYPES})
  get_filename_component(n ${f} NAME_WE)
  list(APPEND NOMOTO_LCM_PY ${NOMOTO_LCM_GEN_DIR}/python/nomoto/${n}.py)
endforeach()
add_custom_command(
  OUTPUT ${NOMOTO_LCM_PY}
  COMMAND ${LCM_GEN} --python --ppath ${NOMOTO_LCM_GEN_DIR}/python ${NOMOTO_LCM_TYPES}
  DEPENDS ${NOMOTO_LCM_TYPES}
  COMMENT "lcm-gen: Python message types")
add_custom_target(nomoto_lcmtypes ALL DEPENDS ${NOMOTO_LCM_HEADERS} ${NOMOTO_LCM_PY})

# --- the LCM side: message conversion and the three processes' loops --------
nomoto_part(lcm USES io sim pilot PRIVATE_LIBS ${LCM_LIBRARY} PkgConfig::SODIUM SOURCES
  src/lcm/node_util.cpp src/lcm/delivery_filter.cpp src/lcm/ship_node.cpp src/lcm/gear_node.cpp src/lcm/pilot_node.cpp
  src/lcm/recorder_node.cpp src/lcm/nmea_node.cpp src/lcm/nmea_authority.cpp src/lcm/nmea_command.cpp src/lcm/nmea_order.cpp src/lcm/nmea_wire.cpp src/lcm/setpoint_sender.cpp src/lcm/log.cpp src/lcm/log_checks.cpp src/lcm/log_events.cpp src/lcm/log_report.cpp
  src/lcm/signing.cpp src/lcm/loop_signing.cpp)
add_dependencies(nomoto_lcm nomoto_lcmtypes)
target_include_directories(nomoto_lcm PUBLIC
  $<BUILD_INTERFACE:${NOMOTO_LCM_GEN_DIR}>
  $<BUILD_INTERFACE:${LCM_INCLUDE_DIR}>)
target_link_libraries(nomoto_lcm PUBLIC ${LCM_LIBRARY})

# (`pip install .`: the library and the extension only, not the CLI, the
# processes, their man pages and the install of a C++ user's files)
if(NOT SKBUILD)
# --- the CLI and the processes ---------------------------------------------
add_library(nomoto_cli_common STATIC apps/cli_common.cpp apps/nmea_args.cpp apps/numbers.cpp apps/processes.cpp apps/verb.cpp apps/interrupt.cpp
  apps/progress.cpp)
target_link_libraries(nomoto_cli_common PUBLIC nomoto_lcm CLI11::CLI11)
# a binary still in the build tree finds the clone's ship files by name (README, "Ship files")
target_compile_definitions(nomoto_cli_common PRIVATE NOMOTO_BUILD_TREE="${CMAKE_CURRENT_BINARY_DIR}"
  NOMOTO_SOURCE_SHIPS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/ships" NOMOTO_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
# the verbs register themselves: they are the executable's own objects (never
# in a static library, whose unreferenced objects the linker would drop)
add_executable(nomoto_cli apps/nomoto_main.cpp apps/recordings.cpp
  apps/verbs/run.cpp apps/verbs/indices.cpp apps/verbs/zigzag.cpp apps/verbs/fit.cpp apps/verbs/freq.cpp
  apps/verbs/limit_cycle.cpp apps/verbs/lcm_tools.cpp apps/verbs/compare.cpp
  apps/verbs/diagnose.cpp apps/verbs/keygen.cpp apps/verbs/keep.cpp apps/verbs/stability.cpp
  apps/verbs/imo.cpp apps/verbs/imo_plot.cpp apps/verbs/tune.cpp apps/verbs/watch.cpp)
set_target_properties(nomoto_cli PROPERTIES OUTPUT_NAME nomoto)
target_compile_definitions(nomoto_cli PRIVATE NOMOTO_VERSION="${PROJECT_VERSION}")
target_link_libraries(nomoto_cli PRIVATE nomoto_cli_common nomoto_report nlohmann_json::nlohmann_json)
foreach(app ship gear pilot record nmea)
  add_executable(nomoto-${app} apps/nomoto_${app}.cpp)
  target_link_libraries(nomoto-${app} PRIVATE nomoto_cli_common)
endforeach()

# --- man pages: help2man on the programs' own --help (scripts/make-man) -----
find_program(HELP2MAN help2man)
if(HELP2MAN)
  set(NOMOTO_MAN_DIR ${CMAKE_CURRENT_BINARY_DIR}/man)
  set(NOMOTO_MAN_PAGES)
  foreach(p nomoto nomoto-ship nomoto-gear nomoto-pilot nomoto-record nomoto-nmea)
    list(APPEND NOMOTO_MAN_PAGES ${NOMOTO_MAN_DIR}/${p}.1)
  endforeach()
  add_custom_command(OUTPUT ${NOMOTO_MAN_PAGES}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/scripts/make-man $<TARGET_FILE_DIR:nomoto_cli> ${NOMOTO_MAN_DIR} ${PROJECT_VERSION}
    DEPENDS nomoto_cli nomoto-ship nomoto-gear nomoto-pilot nomoto-record nomoto-nmea ${CMAKE_CURRENT_SOURCE_DIR}/scripts/make-man
    COMMENT "help2man: the man pages")
  add_custom_target(nomoto_man ALL DEPENDS ${NOMOTO_MAN_PAGES})
  install(FILES ${NOMOTO_MAN_PAGES} DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
else()
  message(STATUS "help2man not found (scripts/setup installs it): no man pages")
endif()

# --- install and export ------------------------------------------------------
include(CMakePackageConfigHelpers)
install(TARGETS nomoto ${NOMOTO_PARTS} EXPORT nomotoTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS nomoto_cli nomoto-ship nomoto-gear nomoto-pilot nomoto-record nomoto-nmea RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${NOMOTO_LCM_GEN_DIR}/nomoto DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.hpp")
install(DIRECTORY lcmtypes/ DESTINATION ${CMAKE_INSTALL_DATADIR}/nomoto/lcmtypes)
install(DIRECTORY ${NOMOTO_LCM_GEN_DIR}/python/nomoto DESTINATION ${CMAKE_INSTALL_DATADIR}/nomoto/python)
install(DIRECTORY include/nomoto DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY ships/ DESTINATION ${CMAKE_INSTALL_DATADIR}/nomoto/ships)
install(EXPORT nomotoTargets NAMESPACE nomoto::
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/nomoto)
configure_package_config_file(cmake/nomotoConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/nomotoConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/nomoto)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/nomotoConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/nomotoConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/nomotoConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/nomoto)
endif()

# The Python extension (nanobind from the Python that builds it: the venv of
# scripts/python-env, or scikit-build-core's for `pip install .`), linking
# the library's parts; the package's Python files beside it in
# BUILD/python/nomoto, so that the tests import the build's package.
set(NOMOTO_PYTHON AUTO CACHE STRING "Build the Python extension: ON, OFF, or AUTO (when nanobind is found)")
if(NOT NOMOTO_PYTHON STREQUAL "OFF")
  find_package(Python 3.8 COMPONENTS Interpreter Development.Module)
  if(Python_FOUND)
    execute_process(COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
                    OUTPUT_STRIP_TRAILING_WHITESPACE OUTPUT_VARIABLE nanobind_ROOT ERROR_QUIET)
  endif()
  if(nanobind_ROOT)
    find_package(nanobind CONFIG)
  endif()
  if(nanobind_FOUND)
    nanobind_add_module(_nomoto NB_STATIC python/src/nomoto_module.cpp)
    target_link_libraries(_nomoto PRIVATE nomoto nomoto_lcm nlohmann_json::nlohmann_json)
    set(pkg ${CMAKE_BINARY_DIR}/python/nomoto)
    set_target_properties(_nomoto PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${pkg})
    file(GLOB NOMOTO_PY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/python/nomoto/*.py
         ${CMAKE_CURRENT_SOURCE_DIR}/python/nomoto/*.pyi ${CMAKE_CURRENT_SOURCE_DIR}/python/nomoto/py.typed)
    foreach(f ${NOMOTO_PY_SOURCES})
      get_filename_component(n ${f} NAME)
      configure_file(${f} ${pkg}/${n} COPYONLY)
    endforeach()
    # the extension's type stubs (nanobind's stubgen) and the PEP 561 marker, for editors
    nanobind_add_stub(_nomoto_stub MODULE nomoto._nomoto OUTPUT ${pkg}/_nomoto.pyi PYTHON_PATH ${CMAKE_BINARY_DIR}/python
                      MARKER_FILE ${pkg}/py.typed DEPENDS _nomoto)
    file(WRITE ${pkg}/_build_paths.py "# the build tree's package: where the clone's ship files are\nSHIPS_DIR = \"${CMAKE_CURRENT_SOURCE_DIR}/ships\"\n")
    if(SKBUILD)  # the wheel: the extension and the library's parts in the package, found by $ORIGIN
      set_target_properties(_nomoto ${NOMOTO_PARTS} PROPERTIES INSTALL_RPATH "$ORIGIN")
      install(TARGETS _nomoto ${NOMOTO_PARTS} LIBRARY DESTINATION nomoto)
      install(DIRECTORY ships/ DESTINATION nomoto/ships)  # (load_ship finds them by name)
      install(FILES ${pkg}/_nomoto.pyi ${pkg}/py.typed DESTINATION nomoto)
    endif()
    message(STATUS "nomoto: the Python extension, with ${Python_EXECUTABLE}")
  elseif(NOMOTO_PYTHON STREQUAL "ON")
    message(FATAL_ERROR "NOMOTO_PYTHON=ON: nanobind not found for ${Python_EXECUTABLE} (scripts/python-env installs it)")
  else()
    message(STATUS "nomoto: no Python extension (nanobind not found; scripts/build uses the venv's Python)")
  endif()
endif()

if(NOMOTO_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
# libFuzzer targets of the readers (clang only: scripts/fuzz --libfuzzer)
if(NOMOTO_LIBFUZZER)
  add_subdirectory(tests/fuzz)
endif()
if(NOMOTO_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# The example plugin, built with the project too (the tests load it; users
# build it against an installed nomoto with examples/plugins/CMakeLists.txt).
add_library(nomoto_example_wave_yaw MODULE examples/plugins/wave_yaw.cpp)
set_target_properties(nomoto_example_wave_yaw PROPERTIES PREFIX "lib" OUTPUT_NAME wave_yaw
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/plugins)
target_link_libraries(nomoto_example_wave_yaw PRIVATE nomoto_model)
