"""Recipes: every shipped recipe runs end to end (``--smoke``), resumes after SIGKILL in any stage,
and trains the rigid twin with the same settings less the spine-only ones."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from scheetah.cli import main
from scheetah.train import recipe as rc


def recipe_dir_of(out: str) -> Path:
    return Path(next(x for x in out.splitlines() if x.startswith("recipe run: "))[len("recipe run: ") :])


@pytest.mark.parametrize(("name", "robot"), [("gallop", "spine"), ("gallop", "rigid"), ("righting", "rigid")])
def test_a_recipe_runs_from_nothing_to_a_policy_folder(tmp_path, capsys, name, robot):
    argv = [
        "train",
        "--recipe",
        name,
        "--robot",
        robot,
        "--smoke",
        "--log-dir",
        str(tmp_path),
        "--no-progress",
    ]
    assert main(argv) == 0
    run = recipe_dir_of(capsys.readouterr().out)
    policy = run / "policy"
    for f in ("policy.onnx", "policy.json", "config.json", "curves.png", "training.json", "model_1.pt"):
        assert (policy / f).is_file(), f
    made = json.loads((policy / "training.json").read_text())
    steps = len(rc.load(name).stages) * 2 * 64 * 24  # 2 iterations x 64 robots x 24 control steps a stage
    assert made == {**made, "recipe": name, "robot": robot, "seed": 0, "policy_steps": steps}
    assert set(made["steps_to"]) <= {"2", "4", "6"} and made["hours"] >= 0
    assert json.loads((policy / "policy.json").read_text())["robot"] == robot
    readme = (policy / "README.md").read_text()
    assert readme.startswith(f"# {name}-{robot}: ")
    assert (
        f"`scheetah train --recipe {name} --robot {robot} --smoke`" in readme
        and "0.0 M policy steps" in readme
    )
    assert f"| 1. {name} | {name} | 2 × 64 | scratch |" in readme
    last_stage = sorted(p for p in run.iterdir() if p.name[:2].isdigit())[-1]
    assert (policy / "commands.txt").read_text() == (last_stage / "commands.txt").read_text()


def _snapshot(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in folder.glob("model_*.pt")}


def test_sigkill_in_the_second_stage_resumes_without_redoing_the_first(tmp_path):
    """The turn recipe (the gallop recipe's two stages, then the turn from the second) killed once
    its second stage has begun: ``--resume`` finishes it and the third, and the first stage's
    checkpoints stay as they were."""
    cli = [sys.executable, "-m", "scheetah.cli", "train"]
    argv = [*cli, "--recipe", "turn", "--smoke", "--log-dir", str(tmp_path), "--no-progress"]
    proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    lines = []
    for line in proc.stdout:
        lines.append(line)
        if line.startswith("stage 2/3"):
            proc.send_signal(signal.SIGKILL)
            break
    proc.wait(timeout=60)
    assert proc.returncode == -signal.SIGKILL, "".join(lines)
    run = recipe_dir_of("".join(lines))
    first = run / "01-gallop"
    before = _snapshot(first)
    assert sorted(before) == ["model_0.pt", "model_1.pt"] and not (run / "policy").exists()
    done = subprocess.run(
        [*cli, "--resume", str(run), "--no-progress"], capture_output=True, text=True, timeout=600
    )
    assert done.returncode == 0, done.stderr[-2000:]
    assert "stage 1/3" not in done.stdout and "stage 2/3" in done.stdout and "stage 3/3" in done.stdout
    assert _snapshot(first) == before
    second = json.loads((run / "02-conditions" / "config.json").read_text())
    assert second["init_from"] == str(first / "model_1.pt")
    third = json.loads((run / "03-turn" / "config.json").read_text())
    assert third["init_from"] == str(run / "02-conditions" / "model_1.pt")  # the turn from the conditions
    assert json.loads((run / "policy" / "training.json").read_text())["policy_steps"] == 3 * (2 * 64 * 24)


def test_the_rigid_twin_gets_every_setting_but_the_spine_only_ones(tmp_path):
    recipe = rc.load("gallop")
    spine = rc.stage_config(recipe, 0, "spine", 0, False, tmp_path)
    rigid = rc.stage_config(recipe, 0, "rigid", 0, False, tmp_path)
    assert spine.env.rewards["spine_undulation"].weight == 1.8
    assert spine.env.rewards["spine_undulation"].params["alpha"] == 0.03
    assert (spine.env.spine_assist_stiffness, spine.env.spine_assist_hold) == (3000, 300)
    assert "spine_undulation" not in rigid.env.rewards and rigid.env.spine_assist_stiffness == 0
    for cfg in (spine, rigid):  # the shared settings reach both
        assert (cfg.env.physics_dt, cfg.env.decimation, cfg.env.armature) == (0.0025, 8, None)  # models/'
        assert not cfg.env.randomization.latency and not cfg.env.randomization.gains  # a nominal robot
        assert cfg.iterations == 1500 and cfg.env.num_envs == 1024
        assert cfg.ppo.max_noise_std == 0.5 and cfg.env.commands.curriculum_edge


def test_the_conditions_stage_goes_on_from_the_gallop_with_its_optimizer_and_ranges(tmp_path):
    recipe = rc.load("gallop")
    assert [(s.name, s.start) for s in recipe.stages] == [("gallop", "scratch"), ("conditions", "gallop")]
    first = rc.stage_dir(tmp_path, 0, recipe.stages[0])
    first.mkdir(parents=True)
    (first / "model_1500.pt").write_bytes(b"")  # where the gallop stage ends
    for robot in ("spine", "rigid"):
        cfg = rc.stage_config(recipe, 1, robot, 0, False, tmp_path)
        assert cfg.init_from == str(first / "model_1500.pt") and cfg.init_optimizer and cfg.init_curriculum
        r = cfg.env.randomization
        assert r.latency and r.bumps and r.gains and r.friction_range == (0.2, 1.0)
        assert cfg.env.commands.jump_fraction == 0.2 and cfg.env.spine_assist_stiffness == 0
        assert ("spine_undulation" in cfg.env.rewards) == (robot == "spine")


def test_turn_takes_the_gallop_recipe_stages_first():
    turn = rc.load("turn")
    assert [s.name for s in turn.stages] == ["gallop", "conditions", "turn"]
    assert turn.stages[:2] == rc.load("gallop").stages and turn.stages[2].start == "conditions"


def test_list_recipes_prints_stages_and_budgets(capsys):
    assert main(["train", "--list-recipes"]) == 0
    out = capsys.readouterr().out
    assert "1. gallop: gallop, 1500 iterations x 1024 robots, from scratch" in out
    assert "2. conditions: gallop, 600 iterations x 1024 robots, from stage gallop" in out
    assert "budget: 51.6 M policy steps per robot" in out  # (1500 + 600) x 1024 x 24
    assert "3. turn: turn, 600 iterations x 1024 robots, from stage conditions" in out


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--recipe", "sprint"], "--recipe sprint: no such recipe"),
        (["gallop", "--recipe", "gallop"], "give TASK or --recipe, not both"),
        (["--recipe", "gallop", "--set", "ppo.gamma=0.9"], "--set: a recipe sets these itself"),
        (["--smoke"], "--smoke runs a recipe's stages"),
        ([], "give a TASK"),
    ],
)
def test_bad_recipe_input_is_one_line_and_exit_2(tmp_path, capsys, argv, message):
    assert main(["train", *argv, "--log-dir", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip()
    assert message in err and len(err.splitlines()) == 1
    assert list(tmp_path.iterdir()) == []


def test_a_malformed_recipe_is_refused():
    stage = {"name": "a", "task": "gallop", "iterations": 1, "num_envs": 1, "start": "b"}
    with pytest.raises(rc.RecipeError, match="starts from 'b', not an earlier stage"):
        rc.Recipe.from_dict({"name": "x", "stages": [stage]}, "x.toml")
    with pytest.raises(rc.RecipeError, match="unknown task 'sprint'"):
        rc.Recipe.from_dict(
            {"name": "x", "stages": [{**stage, "task": "sprint", "start": "scratch"}]}, "x.toml"
        )


def test_a_resumed_stage_takes_the_run_options_as_a_new_one_does(tmp_path, monkeypatch):
    """``--threads``, ``--compile``, ``--backend`` and ``--device`` change where a stage computes, not
    what it learns: a stage resumed from its config.json (written with 0 threads, no compile) trains
    with the ones given now, and its config.json, the run's truth, is left as it was."""
    from scheetah.commands import recipes
    from scheetah.train import run as train_run
    from scheetah.train.run import config_to_dict

    recipe = rc.load("righting")
    stage_dir = rc.stage_dir(tmp_path, 0, recipe.stages[0])
    stage_dir.mkdir(parents=True)
    written = rc.stage_config(recipe, 0, "rigid", 0, True, tmp_path)
    assert (written.env.threads, written.ppo.compile) == (0, False)
    (stage_dir / "config.json").write_text(json.dumps(config_to_dict(written)))
    seen = []
    monkeypatch.setattr(train_run, "train", lambda cfg, *a, **k: seen.append(cfg))
    options = {"threads": 1, "compile": True, "backend": None, "device": None}
    recipes._train_stage(recipe, 0, "rigid", 0, True, tmp_path, False, options)
    (cfg,) = seen
    assert (cfg.env.threads, cfg.ppo.compile, cfg.env.backend) == (1, True, "mujoco")
    assert (stage_dir / "config.json").read_text() == json.dumps(config_to_dict(written))


def _stage(folder: Path, iterations: int, ceilings: list[float]) -> Path:
    """A finished stage's run directory: 10 robots x 24 steps per iteration, one forward ceiling
    per iteration in TensorBoard."""
    from torch.utils.tensorboard import SummaryWriter

    folder.mkdir()
    commands = {"lin_vel_x": [0, 8], "ang_vel_z": [-1, 1]}
    cfg = {
        "iterations": iterations,
        "env": {"num_envs": 10, "commands": commands},
        "ppo": {"num_steps_per_env": 24},
    }
    (folder / "config.json").write_text(json.dumps(cfg))
    with SummaryWriter(str(folder)) as w:
        for it, v in enumerate(ceilings):
            w.add_scalar("Curriculum/max_lin_vel_x", v, it)
    return folder


def test_training_json_counts_each_level_from_the_first_stage_that_reached_it(tmp_path):
    """Two gallop stages, the second opening the whole range at once: 2 and 4 m/s are counted
    where the first stage reached them (iterations 1 and 3: 2 and 4 iterations of 240 steps), 6
    m/s at the second stage's first iteration (after the first stage's 5 iterations)."""
    from scheetah.commands.recipes import training_json

    stages = (rc.Stage("a", "gallop", 5, 10), rc.Stage("b", "gallop", 3, 10, start="a"))
    recipe = rc.Recipe("two", "", stages)
    dirs = [_stage(tmp_path / "a", 5, [1.6, 2.4, 3.2, 4.0, 4.8]), _stage(tmp_path / "b", 3, [8.0, 8.0, 8.0])]
    made = training_json(recipe, "spine", 0, dirs)
    assert made["policy_steps"] == 8 * 240
    assert made["steps_to"] == {"2": 2 * 240, "4": 4 * 240, "6": (5 + 1) * 240}
