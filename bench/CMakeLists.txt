# Google Benchmark programs. Figures go into bench/RESULTS.md with command, machine, date.
add_subdirectory(sim)
add_subdirectory(graph)
add_subdirectory(markov)
