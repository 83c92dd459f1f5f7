# Builds the example effect plugins against an installed nomoto:
#   cmake -S examples/plugins -B build/plugins -DCMAKE_PREFIX_PATH=<nomoto prefix>
cmake_minimum_required(VERSION 3.25)
project(nomoto_plugins LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(nomoto REQUIRED)
add_library(wave_yaw MODULE wave_yaw.cpp)
set_target_properties(wave_yaw PROPERTIES PREFIX "lib")
# the effect interface only: the plugin is loaded into a nomoto that has the rest
target_link_libraries(wave_yaw PRIVATE nomoto::model)
