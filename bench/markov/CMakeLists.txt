# Benchmarks for msfam::markov: the default `master tap` run (target: < 2 s on one core),
# the same dynamics written naively (one Eigen matrix-vector product per subdomain and
# step), and a 10^5-state sparse chain with ~10^6 non-zeros (one master-equation step, the
# UMFPACK stationary solve). Figures in bench/RESULTS.md ("Tapping model").
add_executable(bench_markov bench_markov.cpp)
target_link_libraries(bench_markov PRIVATE msfam::markov benchmark::benchmark msfam::warnings)
