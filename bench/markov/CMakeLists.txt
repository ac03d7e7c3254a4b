# benchmarks for markov/ (placeholder)
