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


def build_parser() -> argparse.ArgumentParser:
    from scheetah.commands.evaluate import add_eval_parser
    from scheetah.commands.tools import add_tool_parsers
    from scheetah.commands.train import add_run_parsers, add_train_parser

    parser = _Parser(
        prog="scheetah",
        description="The S-Cheetah quadruped with a 3-DOF active spine: model, training, evaluation.",
    )
    parser.add_argument("--version", action="version", version=f"scheetah {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    add_tool_parsers(sub, _Parser)
    add_train_parser(sub)
    add_run_parsers(sub)
    add_eval_parser(sub, _Parser)
    return parser


def _viewer_gl(argv: list[str]) -> None:
    """`scheetah play` with a display opens MuJoCo's GLFW viewer: rendering must then not be set to
    EGL (the default for offscreen use), or the process crashes on exit. It has to be chosen before
    the parser's imports load mujoco."""
    from scheetah.play import has_display

    if argv[:1] == ["play"] and "--record" not in argv and has_display():
        os.environ["MUJOCO_GL"] = "glfw"
        os.environ.pop("PYOPENGL_PLATFORM", None)


def main(argv: list[str] | None = None) -> int:
    _viewer_gl(sys.argv[1:] if argv is None else argv)
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except BrokenPipeError:  # output piped into `head` and closed: not an error
        sys.stderr = open(os.devnull, "w")  # noqa: SIM115
        return 0
    except (InputError, OSError) as exc:
        print(f"scheetah {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"scheetah {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
