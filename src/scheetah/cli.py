"""``scheetah``: the one command. Thin: parse, call, report (``scheetah.commands`` holds each
subcommand)."""

from __future__ import annotations

import argparse
import os
import sys

from scheetah import __version__
from scheetah.errors import InputError


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # one line, no usage dump
        self.exit(2, f"{self.prog}: error: {message}\n")


COMMANDS = {
    "render": "film the robot standing, then dropped from 2 m with no policy (lands as it falls), offscreen",
    "bench": "physics steps/s of the bare engine, the env, a naive loop and PPO training, in one run",
    "play": "drive a policy: the viewer and the keyboard with a display, a video without one",
    "model": "the robot model: export it, write its files, describe it",
    "train": "train a task with PPO (rsl-rl) into a run directory; --resume continues one",
    "export": "make a policy folder from a run: ONNX + policy.json, checkpoint, config, commands, curves",
    "curves": "plot a run's TensorBoard curves (rewards, curriculum) to a PNG and print its milestones",
    "eval": "measure policies (experiments write results.json and plots)",
    "analyse": "measurements that explain a training result or a policy's limits",
}
"""Each command's one-line help, in ``--help``'s order: what a command not being run shows. Its
parser proper, built only when it is the one named, sets the same line (tests/test_help.py)."""


_BUILDERS = {
    "render": ("tools", "add_render_parser"),
    "bench": ("tools", "add_bench_parser"),
    "play": ("tools", "add_play_parser"),
    "model": ("tools", "add_model_parser", _Parser),
    "train": ("train", "add_train_parser"),
    "export": ("train", "add_export_parser"),
    "curves": ("train", "add_curves_parser"),
    "eval": ("evaluate", "add_eval_parser", _Parser),
    "analyse": ("analyse", "add_analyse_parser", _Parser),
}
"""Each command's parser builder in ``scheetah.commands``: module, function and, for a command with
subcommands of its own, their parser class."""


def _add_command(sub, name: str) -> None:
    """Command ``name``'s full parser (which imports its config classes, often torch or MuJoCo)."""
    import importlib

    module, function, *parser_class = _BUILDERS[name]
    getattr(importlib.import_module(f"scheetah.commands.{module}"), function)(sub, *parser_class)


def _named_command(argv: list[str]) -> str | None:
    """The command ``argv`` names: its first word that is not an option (the top level's options,
    --help and --version, take no value)."""
    return next((a for a in argv if not a.startswith("-")), None)


def build_parser(argv: list[str] | None = None) -> argparse.ArgumentParser:
    """The command line's parser. With ``argv``, only the command it names is built in full and the
    others as their one-line help, so that ``scheetah --help`` and ``scheetah train --help`` answer
    without loading torch or MuJoCo; without, every command in full."""
    parser = _Parser(
        prog="scheetah",
        description="The S-Cheetah quadruped with a 3-DOF active spine: model, training, evaluation.",
    )
    parser.add_argument("--version", action="version", version=f"scheetah {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    named = _named_command(argv) if argv is not None else None
    for name, line in COMMANDS.items():
        if argv is None or name == named:
            _add_command(sub, name)
        else:
            sub.add_parser(name, help=line)
    return parser


def _command_name(args: argparse.Namespace) -> str:
    """The whole subcommand that ran, e.g. ``eval speed`` or ``model export``."""
    words = [args.command]
    for attr in ("experiment", "model_command", "analysis"):
        if getattr(args, attr, None):
            words.append(getattr(args, attr))
    return " ".join(words)


def _viewer_gl(argv: list[str]) -> None:
    """`scheetah play` with a display opens MuJoCo's GLFW viewer: rendering must then not be set to
    EGL (the default for offscreen use), or the process crashes on exit. It has to be chosen before
    the parser's imports load mujoco."""
    if argv[:1] != ["play"] or "--record" in argv:
        return
    from scheetah.play import has_display

    if has_display():
        os.environ["MUJOCO_GL"] = "glfw"
        os.environ.pop("PYOPENGL_PLATFORM", None)


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    _viewer_gl(argv)
    args = build_parser(argv).parse_args(argv)
    try:
        return args.func(args)
    except BrokenPipeError:  # output piped into `head` and closed: not an error
        sys.stderr = open(os.devnull, "w")  # noqa: SIM115
        return 0
    except (InputError, OSError) as exc:
        print(f"scheetah {_command_name(args)}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"scheetah {_command_name(args)}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
