"""Training: rsl-rl wiring, checkpoints, export."""
