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

include(GNUInstallDirs)
# installed binaries find the installed library
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")

# --- dependencies (Debian packages, see scripts/setup) ----------------------
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(SUNDIALS 6 REQUIRED COMPONENTS cvodes)
find_package(tomlplusplus 3 REQUIRED)
find_package(CLI11 2 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)

# LCM 1.3.1 ships no CMake config: find the header, the library and lcm-gen.
find_path(LCM_INCLUDE_DIR lcm/lcm-cpp.hpp REQUIRED)
find_library(LCM_LIBRARY lcm REQUIRED)
find_program(LCM_GEN lcm-gen REQUIRED)

# --- the library -------------------------------------------------------------
add_library(nomoto SHARED
  src/model/effect.cpp
  src/model/effects/rudder_bias.cpp
  src/model/effects/cubic_yaw.cpp
  src/model/effects/second_order.cpp
  src/model/effects/rudder_rate_limit.cpp
  src/model/effects/sensor_delay.cpp
  src/model/effects/speed_dependence.cpp
  src/model/model.cpp
  src/model/ship.cpp
  src/model/responses.cpp
  src/sim/integrator.cpp
  src/sim/ship_ode.cpp
  src/sim/closed_loop.cpp
  src/sim/sensors.cpp
  src/gear/steering_gear.cpp
  src/pilot/laws.cpp
  src/pilot/programme.cpp
  src/pilot/law_spec.cpp
  src/pilot/autopilot.cpp
  src/ident/derivatives.cpp
  src/ident/fit.cpp
  src/ident/zigzag.cpp
  src/ident/frequency.cpp
  src/io/csv.cpp
)
add_library(nomoto::nomoto ALIAS nomoto)
target_include_directories(nomoto PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(nomoto
  PUBLIC Eigen3::Eigen
  PRIVATE SUNDIALS::cvodes tomlplusplus::tomlplusplus Threads::Threads)
target_compile_options(nomoto PRIVATE -Wall -Wextra -Wpedantic)
set_target_properties(nomoto PROPERTIES POSITION_INDEPENDENT_CODE ON)

# --- LCM message types, generated at build time -----------------------------
file(GLOB NOMOTO_LCM_TYPES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/lcmtypes/*.lcm)
set(NOMOTO_LCM_GEN_DIR ${CMAKE_CURRENT_BINARY_DIR}/lcmtypes)
set(NOMOTO_LCM_HEADERS)
foreach(f ${NOMOTO_LCM_TYPES})
  get_filename_component(n ${f} NAME_WE)
  list(APPEND NOMOTO_LCM_HEADERS ${NOMOTO_LCM_GEN_DIR}/nomoto/${n}.hpp)
endforeach()
add_custom_command(
  OUTPUT ${NOMOTO_LCM_HEADERS}
  COMMAND ${LCM_GEN} --cpp --cpp-std c++11 --cpp-hpath ${NOMOTO_LCM_GEN_DIR} ${NOMOTO_LCM_TYPES}
  DEPENDS ${NOMOTO_LCM_TYPES}
  COMMENT "lcm-gen: C++ message types")
add_custom_target(nomoto_lcmtypes DEPENDS ${NOMOTO_LCM_HEADERS})

# --- the LCM side: message conversion and the three processes' loops --------
add_library(nomoto_lcm SHARED src/io/lcm_nodes.cpp src/io/lcm_log.cpp)
add_library(nomoto::nomoto_lcm ALIAS nomoto_lcm)
add_dependencies(nomoto_lcm nomoto_lcmtypes)
target_include_directories(nomoto_lcm PUBLIC
  $<BUILD_INTERFACE:${NOMOTO_LCM_GEN_DIR}>
  $<BUILD_INTERFACE:${LCM_INCLUDE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(nomoto_lcm PUBLIC nomoto ${LCM_LIBRARY})
target_compile_options(nomoto_lcm PRIVATE -Wall -Wextra)

# --- the CLI and the processes ---------------------------------------------
add_library(nomoto_cli_common STATIC apps/cli_common.cpp apps/processes.cpp)
target_link_libraries(nomoto_cli_common PUBLIC nomoto_lcm CLI11::CLI11)
add_executable(nomoto_cli apps/nomoto_main.cpp)
set_target_properties(nomoto_cli PROPERTIES OUTPUT_NAME nomoto)
target_link_libraries(nomoto_cli PRIVATE nomoto_cli_common nlohmann_json::nlohmann_json)
foreach(app ship gear pilot record)
  add_executable(nomoto-${app} apps/nomoto_${app}.cpp)
  target_link_libraries(nomoto-${app} PRIVATE nomoto_cli_common)
endforeach()

# --- install and export ------------------------------------------------------
include(CMakePackageConfigHelpers)
install(TARGETS nomoto nomoto_lcm EXPORT nomotoTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS nomoto_cli nomoto-ship nomoto-gear nomoto-pilot nomoto-record RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${NOMOTO_LCM_GEN_DIR}/nomoto DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.hpp")
install(DIRECTORY lcmtypes/ DESTINATION ${CMAKE_INSTALL_DATADIR}/nomoto/lcmtypes)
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

if(NOMOTO_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(NOMOTO_BUILD_BENCH)
  add_subdirectory(bench)
endif()
