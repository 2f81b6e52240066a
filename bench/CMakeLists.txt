# Benchmarks are run by hand or by `kdar bench`, never as timed tests.
add_executable(kdar_tracer_bench tracer_bench.cpp)
target_link_libraries(kdar_tracer_bench PRIVATE kdar_host)
add_executable(kdar_analytic_bench analytic_bench.cpp)
target_link_libraries(kdar_analytic_bench PRIVATE kdar_host CLI11::CLI11)
