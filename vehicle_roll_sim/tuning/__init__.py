"""Parameter tuning with NSGA-II (the paper's Section 4)."""
