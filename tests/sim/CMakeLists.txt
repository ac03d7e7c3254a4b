# tests for sim/
