# tests for graph/ (placeholder)
