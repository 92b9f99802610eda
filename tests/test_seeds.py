"""``scheetah eval seeds``: a recipe's runs on several seeds, summarised as the recipes' issue asks
(every seed, the mean, the spread, the median seed, the spine's gain seed by seed)."""

from __future__ import annotations

import json

import pytest

from scheetah.cli import main
from scheetah.errors import InputError
from scheetah.eval.seeds import gains, group, summarise


def test_summary_of_three_seeds_by_hand():
    s = summarise({0: 5.0, 1: 4.0, 2: 6.0})
    assert s["mean"] == 5.0 and s["std"] == pytest.approx(1.0)  # sample std: sqrt((1 + 1) / 2)
    assert (s["min"], s["max"], s["median_seed"]) == (4.0, 6.0, 0)
    # with four, the lower of the middle two: a seed that was run, not a mean of two
    assert summarise({0: 1.0, 1: 3.0, 2: 2.0, 3: 4.0})["median_seed"] == 2


def test_gain_on_the_shared_seeds_only():
    g = gains({0: 5.0, 1: 4.0, 2: 6.0}, {0: 4.0, 1: 4.0, 2: 5.0, 3: 9.0})
    assert g["by_seed"] == {"0": 0.25, "1": 0.0, "2": pytest.approx(0.2)}
    assert g["mean"] == pytest.approx(0.15) and g["median_seed"] == 2
    assert gains({0: 0.5}, {0: 0.0}) is None  # no ratio to a rigid that never does it
    assert gains({0: 5.0}, {1: 4.0}) is None


def _row(recipe, robot, seed, top):
    return {"recipe": recipe, "robot": robot, "seed": seed, "results": {"top_speed": top}}


def test_groups_per_recipe_and_robot_with_the_gain_on_the_spine():
    rows = [_row("gallop", "spine", 0, 5.0), _row("gallop", "rigid", 0, 4.0), _row("gallop", "spine", 1, 4.4),
            _row("gallop", "rigid", 1, 4.0), _row("righting", "spine", 0, 1.0)]  # fmt: skip
    groups = {(g["recipe"], g["robot"]): g for g in group(rows)}
    spine = groups["gallop", "spine"]
    assert spine["numbers"]["top_speed"]["mean"] == pytest.approx(4.7)
    assert spine["gain_over_rigid"]["by_seed"] == {"0": 0.25, "1": pytest.approx(0.1)}
    assert (
        "gain_over_rigid" not in groups["gallop", "rigid"]
        and "gain_over_rigid" not in groups["righting", "spine"]
    )
    with pytest.raises(InputError, match="seed 0 given twice"):
        group([_row("gallop", "spine", 0, 5.0), _row("gallop", "spine", 0, 5.1)])


def test_two_smoke_seeds_measured_and_summarised(tmp_path, capsys):
    runs = []
    for seed in (0, 1):
        argv = ["train", "--recipe", "righting", "--smoke", "--seed", str(seed), "--log-dir", str(tmp_path),
                "--no-progress"]  # fmt: skip
        assert main(argv) == 0
        out = capsys.readouterr().out
        runs.append(next(x for x in out.splitlines() if x.startswith("recipe run: "))[len("recipe run: ") :])
    out_dir = tmp_path / "seeds"
    assert main(["eval", "seeds", *runs, "--trials", "2", "--out", str(out_dir)]) == 0
    printed = capsys.readouterr().out
    report = json.loads((out_dir / "seeds.json").read_text())
    assert [r["seed"] for r in report["runs"]] == [0, 1]
    (spine,) = report["groups"]
    for run, row in zip(runs, report["runs"], strict=True):
        own = json.loads((out_dir / run.rsplit("/", 1)[-1] / "results.json").read_text())
        assert row["results"]["roll180"] == own["roll180"]  # each seed's number is its own run's
        assert spine["numbers"]["roll180"]["by_seed"][str(row["seed"])] == own["roll180"]
    assert "righting spine roll180: seed 0 " in printed and "median seed" in printed


def test_a_folder_without_training_json_is_one_line_and_exit_2(tmp_path, capsys):
    assert main(["eval", "seeds", str(tmp_path), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip()
    assert "no policy/training.json" in err and len(err.splitlines()) == 1
