"""The physics: batched steppers on C MuJoCo (``batch``) and MuJoCo Warp (``warp``), the ground."""

BACKENDS: tuple[str, ...] = ("mujoco", "warp")
"""Physics backends: ``mujoco`` (C MuJoCo on the CPU's cores) and ``warp`` (MuJoCo Warp on a GPU,
or on the CPU for tests)."""
