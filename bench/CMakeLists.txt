find_package(benchmark REQUIRED)
add_executable(loop_bench loop_bench.cpp)
target_include_directories(loop_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(loop_bench PRIVATE nomoto benchmark::benchmark)
