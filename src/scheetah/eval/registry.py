"""The experiments, registered once: what ``scheetah eval <experiment>`` builds its subcommand
from, what ``cmd_eval`` runs and prints, and what ``scheetah eval all`` plans and reports.

Modules and config classes are named as strings and imported only when one is run or its options
are built, so that ``scheetah --help`` loads neither torch nor MuJoCo (tests/test_help.py).
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass, field


@dataclass(frozen=True)
class AllRun:
    """One experiment of ``eval all``: results ``<key>-<robot>[-bullet]`` from the shipped
    ``policies/<task>-<robot>/``."""

    key: str
    """Its name in ``eval all --experiments`` and in the out folder."""
    task: str
    """The task whose shipped policy it runs on."""
    trials: int
    """Trials when ``eval all --trials`` is 0 (quick defaults)."""
    with_policy: bool = True
    """Run too when ``eval all --policy`` names one policy to run everything on."""


@dataclass(frozen=True)
class Experiment:
    """One ``scheetah eval`` subcommand and its place in ``eval all``."""

    name: str
    module: str
    """Its module: ``evaluate(cfg, progress)``, ``OUTPUTS``."""
    config: str
    """Its config class in :attr:`module`."""
    help: str
    """The one-line help of ``scheetah eval --help``."""
    description: str
    """The description of ``scheetah eval <name> --help``."""
    keys: tuple[str, ...] | None = None
    """The result keys printed after a run (None: all)."""
    engines: tuple[str, ...] = ("mujoco",)
    """The engines it runs on; with more than one, ``--engine`` offers them as choices and ``eval
    all --engines`` runs it on each."""
    choices: dict[str, tuple[str, ...]] = field(default_factory=dict)
    """Choices of its other options, by field name."""
    runs: tuple[AllRun, ...] = ()
    """Its runs in ``eval all`` (none: not part of the report)."""
    section: str = ""
    """The function in :mod:`scheetah.eval.report_render` that renders its report section."""
    plots: tuple[str, ...] = ()
    """Its plots shown in the report, per robot."""
    compared: tuple[str, ...] = ()
    """The result keys the report compares between MuJoCo and PyBullet."""

    def option_choices(self) -> dict[str, tuple[str, ...]]:
        """Choices for ``add_config_args``: the engines where there are several, and the others."""
        engine = {"engine": self.engines} if len(self.engines) > 1 else {}
        return {**engine, **self.choices}

    def load(self):
        """Its module and config class (imports them)."""
        module = importlib.import_module(self.module)
        return module, getattr(module, self.config)


ENGINES = ("mujoco", "bullet")

EXPERIMENTS: dict[str, Experiment] = {
    e.name: e
    for e in (
        Experiment(
            "track",
            "scheetah.eval.track",
            "TrackConfig",
            help="does a policy hold a commanded velocity without falling? (mean v_x, falls)",
            description="Robots start standing; the command ramps to (vx, vy, wz); the second half of "
            "the run is measured: mean and spread of v_x, yaw rate, falls. Writes results.json and "
            "track.png.",
        ),
        Experiment(
            "speed",
            "scheetah.eval.speed",
            "SpeedConfig",
            help="the top speed a policy holds, its spine ranges and gait there (paper IV-A)",
            description="From a stand the forward command ramps at --accel to a target and holds "
            "--hold-s; targets rise by --step until every trial falls or the speed saturates (two "
            "targets in a row add under 0.1 m/s). Held: no fall and the std of the speed's --steady-s "
            "moving average under 15 % of its mean over the last --window-s. Top speed: median over "
            "trials. Writes results.json, speed.png, gait.png.",
            keys=("top_speed", "pitch_range", "yaw_range", "roll_range", "gait", "at_target"),
            engines=ENGINES,
            runs=(AllRun("speed", "gallop", 8),),
            section="speed_section",
            plots=("speed.png", "gait.png"),
            compared=("top_speed",),
        ),
        Experiment(
            "turn",
            "scheetah.eval.turn",
            "TurnConfig",
            help="the highest yaw rate a policy holds, in place and at 1 m/s (paper IV-B.1)",
            description="The speed protocol with the yaw-rate command, for v_x = 0 and v_x = "
            "--moving-vx: the median over trials of the highest held yaw rate. Writes results.json "
            "and turn.png.",
            keys=("in_place", "moving"),
            engines=ENGINES,
            runs=(AllRun("turn", "turn", 8),),
            section="turn_section",
            plots=("turn.png",),
            compared=("in_place", "moving"),
        ),
        Experiment(
            "figure8",
            "scheetah.eval.figure8",
            "Figure8Config",
            help="lap time, path error and speed error on the paper's figure-8 (paper IV-B.2)",
            description="The figure-8 of two R = 1 m arcs joined by two crossing 4 m straights; "
            "constant v_x, a proportional controller (--gain; default pure pursuit's 2 v_x / "
            "lookahead) on the heading error to a --lookahead point gives the yaw-rate command. One "
            "lap from the crossing per speed. Writes results.json and figure8.png.",
            keys=("1.0", "1.5", "2.0", "2.5"),
            runs=(AllRun("figure8", "turn", 8),),  # 8 laps, not 2: see AllConfig.trials
            section="figure8_section",
            plots=("figure8.png",),
        ),
        Experiment(
            "righting",
            "scheetah.eval.righting",
            "RightingConfig",
            help="aerial self-righting from 2 m: success rate per initial orientation (paper IV-C)",
            description="Drops from --height with (roll, pitch) = (0, 90), (135, 45), (180, 0) degrees, "
            "random yaw, noise on roll and pitch, joints at default +- 0.1 rad. Success: upright "
            "within 25 degrees on three feet after --seconds, no trunk or spine-link contact. Writes "
            "results.json and righting.png.",
            keys=("pitch90", "roll135_pitch45", "roll180"),
            engines=ENGINES,
            runs=(AllRun("righting", "righting", 100),),
            section="righting_section",
            plots=("righting.png",),
            compared=("pitch90", "roll135_pitch45", "roll180"),
        ),
        Experiment(
            "robust",
            "scheetah.eval.robust",
            "RobustConfig",
            help="falls and speed under latency, slippery floors, a command step, bumps (gallop or "
            "turn policy)",
            description="Gallop policies at 3 and 6 m/s, turn policies at (1 m/s, 4 rad/s), each "
            "under: nominal, 20 and 40 ms of action latency, floor friction 0.4 and 0.2, a command "
            "given at once (0 -> the fastest command) and ground bumps 0-4 cm high. The command "
            "ramps at --accel and holds --hold-s; the last --window-s is measured: falls out of "
            "--trials, mean speed of the robots that stayed up, diverged robots. Writes results.json "
            "and robust.md.",
            keys=("summary",),
            # 4 trials, not robust's own 8: 11 short batches per policy keep `eval all` quick
            # with one --policy, robust picks its commands by the policy's task: robust-turn is not run
            runs=(AllRun("robust", "gallop", 4), AllRun("robust-turn", "turn", 4, with_policy=False)),
            section="robust_section",
        ),
    )
}
"""Every ``scheetah eval`` experiment, in ``scheetah eval --help``'s order and report.md's."""


def all_runs() -> dict[str, tuple[Experiment, AllRun]]:
    """Each ``eval all`` experiment by its key, with its experiment, in the report's order."""
    return {run.key: (e, run) for e in EXPERIMENTS.values() for run in e.runs}


def experiment_for_task(task: str) -> tuple[Experiment, AllRun]:
    """The experiment a policy of ``task`` is measured by first (gallop: speed, turn: turn,
    righting: righting) and its ``eval all`` run."""
    for e in EXPERIMENTS.values():
        for run in e.runs:
            if run.task == task:
                return e, run
    raise KeyError(task)
