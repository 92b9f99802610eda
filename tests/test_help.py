"""``scheetah --help``, ``scheetah train --help`` and ``--version`` answer without loading torch or
MuJoCo: each command's full parser is built only when it is the one named."""

from __future__ import annotations

import subprocess
import sys

import pytest

from scheetah import __version__
from scheetah.cli import COMMANDS, build_parser

HEAVY = ("torch", "mujoco")

PROBE = """
import sys
from scheetah.cli import main
try:
    main(sys.argv[1:])
except SystemExit:
    pass
print("LOADED", *sorted(m for m in {heavy!r} if m in sys.modules), file=sys.stderr)
"""


def _probe(*args: str) -> tuple[str, list[str]]:
    """stdout of ``scheetah ARGS`` in a fresh interpreter, and which of HEAVY it imported."""
    proc = subprocess.run(
        [sys.executable, "-c", PROBE.format(heavy=HEAVY), *args], capture_output=True, text=True, timeout=120
    )
    line = next(li for li in proc.stderr.splitlines() if li.startswith("LOADED"))
    return proc.stdout, line.split()[1:]


@pytest.mark.parametrize("args", [["--help"], ["train", "--help"], ["--version"]])
def test_help_does_not_import_torch_or_mujoco(args):
    out, loaded = _probe(*args)
    assert loaded == [], (args, loaded)
    assert out.strip(), args


def test_version_prints_the_version():
    proc = subprocess.run(
        [sys.executable, "-m", "scheetah.cli", "--version"], capture_output=True, text=True, timeout=120
    )
    assert proc.returncode == 0 and proc.stdout.strip() == f"scheetah {__version__}"


def test_top_level_help_lists_every_command():
    out, _ = _probe("--help")
    words = " ".join(out.split())  # argparse wraps the lines
    for name, line in COMMANDS.items():
        assert f"{name} {line}" in words, name


def test_light_lines_match_the_full_parsers():
    """The one-line help shown for a command not being run is the one its own parser sets."""
    full = build_parser()
    sub = next(a for a in full._actions if a.dest == "command")
    lines = {a.dest: a.help for a in sub._choices_actions}
    assert lines == COMMANDS


def test_train_task_names_match_the_tasks():
    from scheetah.commands.train_args import TASK_NAMES
    from scheetah.tasks import TASKS

    assert TASK_NAMES == tuple(TASKS)


def test_train_flags_are_the_fields_of_train_args():
    """Every ``scheetah train`` option is a ``TrainArgs`` field, parsed to its type: ``--set``
    once per field, ``--no-progress`` off, unnamed options None (the task's or the run's value)."""
    import dataclasses

    from scheetah.commands.train_args import TrainArgs
    from scheetah.config import config_from_args

    argv = ["train", "turn", "--seed", "0", "--set", "a=1", "--set", "b=2", "--no-progress", "--smoke"]
    args = config_from_args(TrainArgs, build_parser(argv).parse_args(argv))
    assert (args.task, args.seed, args.set, args.progress, args.smoke) == (
        "turn",
        0,
        ("a=1", "b=2"),
        False,
        True,
    )
    assert args.num_envs is None and args.log_dir == "runs"
    assert args.given(("seed", "num_envs", "set", "smoke", "list_recipes")) == ["--seed", "--set", "--smoke"]
    parser = build_parser(["train"])
    train = next(a for a in parser._actions if a.dest == "command").choices["train"]
    dests = {a.dest for a in train._actions} - {"help", "func"}
    assert dests == {f.name for f in dataclasses.fields(TrainArgs)}


def _subparser(parser, *names):
    for name in names:
        parser = next(a for a in parser._actions if a.dest in ("command", "analysis")).choices[name]
    return parser


def test_analyse_arguments_are_the_fields_of_their_configs():
    """Each ``scheetah analyse`` subcommand takes exactly its config's fields (and ``--json``), its
    policy or run as the positional argument, and parses them into that config."""
    import dataclasses
    import importlib

    from scheetah.analyse import OutputArgs
    from scheetah.commands.analyse import ANALYSES
    from scheetah.config import config_from_args

    parser = build_parser(["analyse"])
    for name, module in ANALYSES.items():
        mod = importlib.import_module(module)
        sub = _subparser(parser, "analyse", name)
        configs = [v for v in vars(mod).values() if dataclasses.is_dataclass(v) and v.__module__ == module]
        fields = {f.name for c in (*configs, OutputArgs) for f in dataclasses.fields(c)}
        dests = {a.dest for a in sub._actions} - {"help"}
        assert dests == fields, name
        assert [a.dest for a in sub._actions if not a.option_strings][:1] in (
            ["policy"],
            ["run"],
            ["policies"],
        )

    from scheetah.analyse.noise import NoiseConfig
    from scheetah.analyse.tracking import TrackingConfig

    args = parser.parse_args(["analyse", "tracking", "a", "b", "--vx", "1.5", "--json", "o.json"])
    cfg = config_from_args(TrackingConfig, args)
    assert (cfg.policies, cfg.vx, args.json) == (("a", "b"), 1.5, "o.json")
    cfg = config_from_args(NoiseConfig, parser.parse_args(["analyse", "noise", "RUN"]))
    assert (cfg.run, cfg.checkpoint, cfg.vx) == ("RUN", None, 2.4)
    args = parser.parse_args(["analyse", "offsets", "P", "--vx", "2", "0", "yaw_spine=-0.4"])
    assert (args.policy, args.vx, args.sets) == ("P", 2.0, ["0", "yaw_spine=-0.4"])


@pytest.mark.parametrize(
    "argv", [["analyse", "tracking"], ["analyse", "noise"], ["curves"], ["eval", "seeds"]]
)
def test_a_missing_positional_is_a_usage_error(argv, capsys):
    with pytest.raises(SystemExit) as exc:
        build_parser(argv).parse_args(argv)
    assert exc.value.code == 2
    assert "the following arguments are required" in capsys.readouterr().err
