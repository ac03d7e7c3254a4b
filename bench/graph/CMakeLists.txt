# benchmarks for graph/ (placeholder)
