"""Environments: the batched locomotion VecEnv and a Gymnasium single-robot view."""
