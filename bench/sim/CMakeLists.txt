# Benchmarks for msfam::sim: the pair loop (energy, gradient, Gauss–Newton rows), one
# minimization after a reference-protocol compression step, whole trials per protocol.
# Figures in bench/RESULTS.md ("Kernels and graphs").
add_executable(bench_sim bench_sim.cpp)
target_link_libraries(bench_sim PRIVATE msfam::sim benchmark::benchmark msfam::warnings)
