"""The paper's JaxPlan experiments and ours: sweeps that resume from a JSONL file, figures and tables."""
