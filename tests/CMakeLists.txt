# GoogleTest suite, run by ctest. Long validation runs carry the label `long` and are
# left out by default (.ci/run uses `ctest -LE long`); run them with `ctest -L long`.
include(GoogleTest)
add_subdirectory(sim)
add_subdirectory(graph)
add_subdirectory(markov)
add_subdirectory(io)
add_subdirectory(tools)
add_subdirectory(fuzz)
