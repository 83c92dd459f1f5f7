# A downstream project using an installed nomoto through find_package.
cmake_minimum_required(VERSION 3.25)
project(nomoto_downstream LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(nomoto REQUIRED)
add_executable(downstream main.cpp)
target_link_libraries(downstream PRIVATE nomoto::nomoto)
