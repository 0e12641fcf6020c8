find_package(benchmark REQUIRED)
add_executable(bench_select bench_select.cpp)
target_link_libraries(bench_select PRIVATE boms_select benchmark::benchmark)
