"""``scheetah train``'s options as one dataclass: its fields and their docstrings are the flags.

Only where and how a run starts is here; what a run learns is its task config, set field by field
with ``--set KEY=VALUE`` (``--print-config`` lists the keys). An option left at None takes the
task's value, or a resumed run's own.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from scheetah import checks as C
from scheetah.robot.spec import VARIANTS
from scheetah.sim import BACKENDS

TASK_NAMES = ("gallop", "turn", "righting")
"""``scheetah.tasks.TASKS``'s names, here so that ``train --help`` does not import the tasks (and
torch); tests/test_help.py checks that the two agree."""


@dataclass(frozen=True)
class TrainArgs:
    """What ``scheetah train`` is told on its command line."""

    task: str | None = field(default=None, metadata={"positional": True, "choices": TASK_NAMES})
    """gallop, turn or righting."""
    recipe: str | None = field(default=None, metadata={"metavar": "NAME"})
    """Train a shipped policy from scratch: every stage of recipe NAME."""
    list_recipes: bool = field(default=False, metadata={"switch": True})
    """Print the recipes, their stages and budgets."""
    smoke: bool = field(default=False, metadata={"switch": True})
    """With --recipe: each stage for 2 iterations on 64 robots (a test)."""
    robot: str | None = field(default=None, metadata={"choices": VARIANTS})
    """Robot variant (default: spine)."""
    num_envs: int | None = None
    """Robots simulated together (default: the task's, 4096)."""
    iterations: int | None = None
    """PPO iterations in total (default: the task's)."""
    seed: int | None = None
    """Random seed (default: 0)."""
    threads: int | None = None
    """Physics threads, 0 = all cores (default: 0)."""
    backend: str | None = field(default=None, metadata={"choices": BACKENDS})
    """Physics engine: mujoco (C MuJoCo on the CPU) or warp (MuJoCo Warp, pip install
    'scheetah[gpu]') (default: mujoco)."""
    device: str | None = None
    """Where the networks learn, and the warp backend simulates: cpu, cuda or cuda:N (default: cpu)."""
    compile: bool | None = None
    """torch.compile the networks: a faster PPO update after a compilation at the start (default:
    off; needs a C++ compiler)."""
    save_interval: int | None = None
    """Iterations between checkpoints (default: 50)."""
    resume: str | None = field(default=None, metadata={"metavar": "RUN_DIR"})
    """Continue the run in RUN_DIR from its newest checkpoint."""
    log_dir: str = "runs"
    """Where new run directories go."""
    set: tuple[str, ...] = field(default=(), metadata={"metavar": "KEY=VALUE"})
    """Set any config field, e.g. ppo.learning_rate=5e-4 (once per field)."""
    print_config: bool = field(default=False, metadata={"switch": True})
    """Print the resolved config as JSON and exit."""
    init_from: str | None = field(default=None, metadata={"metavar": "CHECKPOINT"})
    """Start the networks from a checkpoint (or run directory) of the same robot: a warm start from
    an easier task."""
    init_from_rigid: str | None = field(default=None, metadata={"metavar": "CHECKPOINT"})
    """Start a spine run from a rigid-trunk checkpoint (or run directory): its leg weights, the
    spine's inputs weighing nothing and its outputs at zero (the spine held straight), their noise
    std init_spine_std."""
    progress: bool = True
    """Show a progress bar."""

    def __post_init__(self) -> None:
        C.check(self)

    def given(self, names: tuple[str, ...]) -> list[str]:
        """The flags among ``names`` given on the command line, as ``--flag-name``."""

        def unset(value) -> bool:  # not falsiness: --seed 0 is a value too
            return value is None or value is False or value in ("", ())

        return ["--" + n.replace("_", "-") for n in names if not unset(getattr(self, n))]
