# tests for markov/ (placeholder)
