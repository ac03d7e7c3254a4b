# Benchmarks for msfam::graph: 10^6-state functional graphs (orbits, transients, basins,
# contraction), SCCs and the absorbing-chain solve of stochastic maps. Figures in
# bench/RESULTS.md ("Kernels and graphs").
add_executable(bench_graph bench_graph.cpp)
target_link_libraries(bench_graph PRIVATE msfam::graph benchmark::benchmark msfam::warnings)
