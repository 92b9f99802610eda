"""The batched simulation: physics only, no RL."""
