"""The experiment registry (``scheetah.eval.registry``) and what is built from it agree: the ``eval``
subcommands, ``eval all --experiments``, the report's sections; and the report's paper numbers come
from the one table, ``scheetah.eval.paper``."""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

import pytest

from scheetah.checks import ConfigError
from scheetah.cli import build_parser
from scheetah.config import config_from_args
from scheetah.eval import paper, report_render
from scheetah.eval.registry import ENGINES, EXPERIMENTS, all_runs
from scheetah.eval.report import AllConfig, render


def _eval_subparsers() -> tuple[dict[str, argparse.ArgumentParser], dict[str, str]]:
    """``scheetah eval``'s subcommands and their one-line helps."""
    full = build_parser(["eval"])
    sub = next(a for a in full._actions if a.dest == "command")
    esub = next(a for a in sub.choices["eval"]._actions if a.dest == "experiment")
    return esub.choices, {a.dest: a.help for a in esub._choices_actions}


def test_every_registered_experiment_is_an_eval_subcommand():
    parsers, helps = _eval_subparsers()
    assert list(parsers) == [*EXPERIMENTS, "all", "seeds"]  # the registry's, then those over many policies
    for name, experiment in EXPERIMENTS.items():
        parser = parsers[name]
        assert helps[name] == experiment.help and parser.description == experiment.description
        module, cls = experiment.load()
        assert callable(module.evaluate) and "results.json" in module.OUTPUTS
        flags = {a.dest: a for a in parser._actions}
        assert {f.name for f in dataclasses.fields(cls)} <= set(flags), name
        for option, choices in experiment.option_choices().items():
            assert tuple(flags[option].choices) == choices, (name, option)
        if len(experiment.engines) > 1:  # eval all passes --engine to these only
            assert set(experiment.engines) <= set(ENGINES) and "engine" in flags, name


def test_eval_all_accepts_every_registered_run_and_only_those():
    parsers, _ = _eval_subparsers()
    runs = all_runs()
    assert list(runs) == ["speed", "turn", "figure8", "righting", "robust", "robust-turn"]
    assert AllConfig().experiments == ",".join(runs)  # the default runs them all
    for key, (experiment, run) in runs.items():
        assert experiment.name in EXPERIMENTS and run.task in ("gallop", "turn", "righting")
        args = parsers["all"].parse_args(["--experiments", key])
        assert config_from_args(AllConfig, args).experiments == key
        for engine in experiment.engines:
            assert AllConfig(experiments=key, engines=engine).engines == engine
    with pytest.raises(ConfigError, match="unknown track"):  # track is no part of the report
        AllConfig(experiments="speed,track")
    for experiment in EXPERIMENTS.values():
        assert bool(experiment.runs) == bool(experiment.section), experiment.name
        if experiment.section:
            assert callable(getattr(report_render, experiment.section)), experiment.section


RESULTS = {
    "speed-spine": {"top_speed": 6.2, "gait": "rotary gallop (G2)", "pitch_range": [-0.62, 0.25]},
    "speed-rigid": {"top_speed": 5.0, "gait": "half-bound", "pitch_range": None},
    "turn-spine": {"in_place": 5.0, "moving": 8.0},
    "turn-rigid": {"in_place": 3.0, "moving": 2.0},
    "figure8-spine": {
        v: {"time": 9.0, "path_error": 0.04, "velocity_error": 0.2} for v in paper.FIGURE8["spine"]
    },
    "figure8-rigid": None,
    "righting-spine": {"pitch90": 0.97, "roll135_pitch45": 0.91, "roll180": 0.99},
    "righting-rigid": {"pitch90": 0.1, "roll135_pitch45": 0.2, "roll180": 0.0},
}
"""Fixed results: no simulation."""


def test_the_report_shows_the_paper_numbers_of_the_one_table():
    text = render(RESULTS, Path("."))
    for robot, p in paper.TOP_SPEED.items():
        here = f"{RESULTS[f'speed-{robot}']['top_speed']:.2f}"
        assert f"| {robot} | {here} | {p['mujoco']} | {p['isaac']} |" in text
    for robot, p in paper.TURN.items():
        x, pi, pm = RESULTS[f"turn-{robot}"], p["in_place"], p["moving"]
        cells = [robot, f"{x['in_place']:.2f}", f"{pi['mujoco']} / {pi['isaac']}", f"{x['moving']:.2f}"]
        assert "| " + " | ".join(cells) + f" | {pm['mujoco']} / {pm['isaac']} |" in text
    for vx, s in paper.FIGURE8["spine"].items():
        r = paper.FIGURE8["rigid"][vx]
        cells = [
            f"{vx}",
            "9.00 / 0.040 / 0.200",
            f"{s[0]} / {s[1]} / {s[2]}",
            "— / — / —",
            f"{r[0]} / {r[1]} / {r[2]}",
        ]
        assert "| " + " | ".join(cells) + " |" in text
    for robot, cases in paper.RIGHTING.items():
        for p in cases.values():
            assert f"{p['mujoco']:.0%} / {p['isaac']:.0%}" in text, robot
    speed = (
        "| top speed, spine (m/s) | 6.20, rotary gallop (G2) | ≥ 6.0, rotary gallop (G2) | ≥ 6.9 | reached |"
    )
    assert speed in text
    assert (
        "| figure-8 at 2.0 m/s, spine | 9.00 s, 0.040 m | ≤ 9.2 s, ≤ 0.044 m | ≤ 8.5 s, ≤ 0.034 m |" in text
    )


def test_a_changed_paper_number_changes_every_place_it_is_shown(monkeypatch):
    """Tables and targets read the one table: change it and both follow."""
    monkeypatch.setitem(paper.TOP_SPEED["spine"], "mujoco", 6.3)
    monkeypatch.setitem(paper.TURN["spine"]["moving"], "mujoco", 6.7)
    monkeypatch.setitem(paper.RIGHTING["spine"]["roll180"], "mujoco", 0.99)
    text = render(RESULTS, Path("."))
    assert "| spine | 6.20 | 6.3 | 6.9 |" in text
    assert (
        "| top speed, spine (m/s) | 6.20, rotary gallop (G2) | ≥ 6.3, rotary gallop (G2) | ≥ 6.9 | not"
        in text
    )
    assert "| turn at 1 m/s, spine (rad/s) | 8.00 | ≥ 6.7 | ≥ 7.8 | aim reached |" in text
    assert "| roll 180° | 99% | 99% / 98% |" in text and "≥ 96 / 90 / 99 %" in text
