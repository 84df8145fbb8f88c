# Benchmarks: built with the project, never run by ctest.
add_executable(bench_throughput bench_throughput.cpp bare_loop.cpp)
target_link_libraries(bench_throughput PRIVATE sph_app)
target_compile_definitions(bench_throughput PRIVATE SPLITSPH_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_include_directories(bench_throughput PRIVATE ${CMAKE_SOURCE_DIR})
add_executable(bench_partition bench_partition.cpp)
target_link_libraries(bench_partition PRIVATE sph_io)
add_executable(bench_checkpoint bench_checkpoint.cpp)
target_link_libraries(bench_checkpoint PRIVATE sph_io)
