"""Warm starts: --init-from, init_optimizer, --init-from-rigid; milestones and compared curves."""

from __future__ import annotations

import json

import pytest
import torch

from scheetah.tasks import make_task
from scheetah.train import overrides
from scheetah.train.run import config_to_dict, newest_checkpoint
from tests.helpers import TINY, run_dir_of, scheetah, tiny


def test_warm_start_copies_the_networks_not_the_optimizer(finished_run, tmp_path):
    """--init-from starts a new task's run from another run's networks: its first checkpoint's
    normaliser count is the source's plus this run's samples, and the iteration count starts at 0."""
    proc = scheetah("train", "turn", *TINY, "--iterations", "1", "--init-from", str(finished_run),
                    "--log-dir", "runs", cwd=tmp_path)  # fmt: skip
    assert proc.returncode == 0, proc.stderr[-1500:]
    run = tmp_path / run_dir_of(proc.stdout)
    assert json.loads((run / "config.json").read_text())["init_from"] == str(newest_checkpoint(finished_run))
    assert sorted(p.name for p in run.glob("model_*.pt")) == ["model_0.pt"]
    src = torch.load(newest_checkpoint(finished_run), weights_only=True)["actor_state_dict"]
    new = torch.load(run / "model_0.pt", weights_only=True)["actor_state_dict"]
    key = next(k for k in src if k.endswith("count"))
    assert int(new[key]) == int(src[key]) + 16 * 8  # 3 source iterations + 1 here, 16 envs x 8 steps
    # the other robot's checkpoint is refused in one line
    bad = scheetah("train", "turn", "--robot", "rigid", *TINY, "--iterations", "1", "--init-from",
                   str(finished_run), "--log-dir", "runs2", cwd=tmp_path)  # fmt: skip
    assert bad.returncode == 2 and "spine" in bad.stderr.strip().splitlines()[-1]
    assert not (tmp_path / "runs2").exists()  # refused before anything was written


def test_init_optimizer_carries_adams_state_and_learning_rate(finished_run, tmp_path):
    """With init_optimizer=true the new run's optimizer is the source's (its adaptive learning rate
    and Adam step count go on from there); without it Adam starts fresh at ppo.learning_rate."""
    src = torch.load(newest_checkpoint(finished_run), weights_only=True)
    src_steps = next(iter(src["optimizer_state_dict"]["state"].values()))["step"]
    runs = {}
    for name, extra in (("carried", ["--set", "init_optimizer=true"]), ("fresh", [])):
        proc = scheetah("train", "turn", *TINY, "--iterations", "1", "--init-from", str(finished_run),
                        "--log-dir", name, *extra, cwd=tmp_path)  # fmt: skip
        assert proc.returncode == 0, proc.stderr[-1500:]
        run = tmp_path / run_dir_of(proc.stdout)
        runs[name] = torch.load(run / "model_0.pt", weights_only=True)["optimizer_state_dict"]
    step = {k: next(iter(v["state"].values()))["step"] for k, v in runs.items()}
    updates = step["fresh"]  # one iteration's optimizer steps
    assert updates > 0 and step["carried"] == src_steps + updates
    bad = scheetah("train", "turn", *TINY, "--iterations", "1", "--set", "init_optimizer=true",
                   "--log-dir", "runs3", cwd=tmp_path)  # fmt: skip
    assert bad.returncode == 2 and "--init-from" in bad.stderr.strip().splitlines()[-1]


def test_milestones_count_steps_and_training_hours_to_each_curriculum_level(tmp_path):
    from torch.utils.tensorboard import SummaryWriter

    from scheetah.train.curves import milestone_lines, milestones

    cfg = config_to_dict(make_task("gallop", "spine"))
    cfg["env"]["num_envs"], cfg["ppo"]["num_steps_per_env"] = 100, 10  # 1000 policy steps per iteration
    (tmp_path / "config.json").write_text(json.dumps(cfg))
    writer = SummaryWriter(str(tmp_path))
    for it in range(10):  # 0.8 m/s until iteration 3, 2.4 from 4, 4.0 from 7; never 6
        writer.add_scalar("Curriculum/max_lin_vel_x", 0.8 if it < 4 else 2.4 if it < 7 else 4.0, it)
        writer.add_scalar("Curriculum/max_ang_vel_z", 0.5, it)  # the gallop's full yaw range: no milestone
        writer.add_scalar("Perf/collection_time", 300.0, it)
        writer.add_scalar("Perf/learning_time", 60.0, it)
    writer.close()
    rows = milestones(tmp_path)
    assert [(r["level"], r["iteration"]) for r in rows] == [(2.0, 4), (4.0, 7), (6.0, None)]
    assert rows[0]["policy_steps"] == 5000 and rows[1]["policy_steps"] == 8000
    assert rows[0]["hours"] == pytest.approx(5 * 360 / 3600) and rows[1]["hours"] == pytest.approx(0.8)
    lines = milestone_lines(rows)
    assert lines[1] == "max_lin_vel_x >= 4 m/s: iteration 7, 0.0 M policy steps, 0.80 h"
    assert lines[2] == "max_lin_vel_x >= 6 m/s: not reached"


def test_init_from_rigid_carries_the_rigid_policy_over_to_the_spine(finished_run, tmp_path):
    """A spine run started from a rigid checkpoint acts as the rigid policy on the legs whatever its
    spine joints read, and holds its spine straight (zero spine actions) with its own noise."""
    from scheetah.envs.locomotion import LocomotionEnv
    from scheetah.train.run import Runner, load_run_config, warm_start
    from scheetah.train.transplant import index_map

    proc = scheetah("train", "gallop", "--robot", "rigid", *TINY, "--iterations", "1", "--log-dir", "runs",
                    cwd=tmp_path)  # fmt: skip
    assert proc.returncode == 0, proc.stderr[-1500:]
    rigid_run = tmp_path / run_dir_of(proc.stdout)
    cfg_r = load_run_config(rigid_run)
    cfg_r = overrides.with_values(cfg_r, {"env.num_envs": 2})
    rigid = Runner(LocomotionEnv(cfg_r.env), cfg_r, log_dir=None)
    rigid.restore(newest_checkpoint(rigid_run))
    cfg_s = overrides.apply(make_task("gallop", "spine"), "ppo.hidden_dims=16,16")  # the tiny run's network
    cfg_s = overrides.with_values(cfg_s, {"env.num_envs": 2, "init_from_rigid": True, "init_spine_std": 0.3})
    spine = Runner(LocomotionEnv(cfg_s.env), cfg_s, log_dir=None)
    warm_start(spine, rigid_run, cfg_s)

    mapping, rigid_size = index_map("policy")
    assert len(mapping) == 57 and rigid_size == 48 and mapping.count(-1) == 9  # 3 spine joints x 3 terms
    keep = [i for i, j in enumerate(mapping) if j >= 0]
    obs = torch.randn(5, 57, generator=torch.Generator().manual_seed(0))
    act_r = rigid.alg.get_policy().as_onnx(verbose=False).eval()(obs[:, keep])
    act_s = spine.alg.get_policy().as_onnx(verbose=False).eval()(obs)
    assert torch.allclose(act_s[:, :12], act_r, atol=1e-5) and torch.all(act_s[:, 12:] == 0)
    other = obs.clone()
    other[:, [i for i, j in enumerate(mapping) if j < 0]] = 5.0  # whatever the spine reads
    assert torch.allclose(spine.alg.get_policy().as_onnx(verbose=False).eval()(other), act_s, atol=1e-6)
    std = spine.alg.get_policy().state_dict()["distribution.std_param"]
    src = torch.load(newest_checkpoint(rigid_run), weights_only=True)["actor_state_dict"]
    assert torch.allclose(std[:12], src["distribution.std_param"]) and torch.all(std[12:] == 0.3)

    # only a spine run takes it, in one line and before anything is written
    bad = scheetah("train", "gallop", "--robot", "rigid", *TINY, "--iterations", "1", "--init-from-rigid",
                   str(rigid_run), "--log-dir", "runs2", cwd=tmp_path)  # fmt: skip
    assert bad.returncode == 2 and "--robot spine" in bad.stderr.strip().splitlines()[-1]
    assert not (tmp_path / "runs2").exists()
    # and only from a rigid checkpoint (finished_run is a spine run)
    bad = scheetah("train", "gallop", *TINY, "--iterations", "1", "--init-from-rigid", str(finished_run),
                   "--log-dir", "runs2", cwd=tmp_path)  # fmt: skip
    last = bad.stderr.strip().splitlines()[-1]
    assert bad.returncode == 2 and "--init-from-rigid" in last and "spine, not rigid" in last
    assert not (tmp_path / "runs2").exists()


def test_curves_compares_runs_by_policy_steps(finished_run, tmp_path):
    from scheetah.cli import main
    from scheetah.train.curves import curriculum_by_steps

    lin = curriculum_by_steps(finished_run)["max_lin_vel_x"]
    assert [s for s, _ in lin] == [16 * 8, 2 * 16 * 8, 3 * 16 * 8]  # (iteration + 1) x robots x steps
    out = tmp_path / "cmp.png"
    assert main(["curves", str(finished_run), str(finished_run), "--out", str(out)]) == 0
    assert out.stat().st_size > 10_000


def test_curves_tabulates_when_each_run_reached_each_ceiling(tmp_path):
    """Two runs of 100,000 policy steps per iteration: one reaches 1.6 m/s at iteration 2 and 2.4 at
    5 (0.3 M and 0.6 M steps, iterations counted from 0), the other 1.6 at 4 and never 2.4; both
    logged 8 iterations (0.8 M steps)."""
    from torch.utils.tensorboard import SummaryWriter

    from scheetah.train.curves import ceiling_table

    cfg = config_to_dict(make_task("gallop", "spine"))
    cfg["env"]["num_envs"], cfg["ppo"]["num_steps_per_env"] = 10_000, 10
    runs = []
    for name, grow in (("fast", (2, 5)), ("slow", (4, 99))):
        run = tmp_path / name
        run.mkdir()
        (run / "config.json").write_text(json.dumps(cfg))
        writer = SummaryWriter(str(run))
        for it in range(8):
            writer.add_scalar("Curriculum/max_lin_vel_x", 0.8 + 0.8 * sum(it >= g for g in grow), it)
        writer.close()
        runs.append(run)
    assert ceiling_table(runs, ["fast", "slow"]) == [
        "| run | 1.6 m/s | 2.4 m/s | last |",
        "| --- | --- | --- | --- |",
        "| fast | 0.3 M | 0.6 M | 0.8 M (iteration 7) |",
        "| slow | 0.5 M | – | 0.8 M (iteration 7) |",
    ]


def test_the_noise_cap_holds_the_std_under_it_and_leaves_it_free_to_fall(tmp_path):
    """``ppo.max_noise_std``: the std parameter starts at the cap (not at init_noise_std 1.0, where a
    clamp alone would leave it with no gradient for the whole run) and stays at or under it."""
    from scheetah.envs.locomotion import LocomotionEnv
    from scheetah.tasks import make_task
    from scheetah.train.run import Runner

    cfg = tiny(make_task("gallop", "rigid"), ppo__max_noise_std=0.3)
    runner = Runner(LocomotionEnv(cfg.env), cfg, log_dir=None)
    std = runner.alg.actor.distribution.std_param
    assert torch.allclose(std, torch.full_like(std, 0.3))
    runner.learn(3)
    assert (std <= 0.3 + 1e-7).all() and std.requires_grad
    assert (std < 0.3 - 1e-4).any()  # the gradient reaches it: some joint's noise came down


def test_init_curriculum_starts_at_the_checkpoints_ranges(finished_run, tmp_path):
    """With init_curriculum=true the new run's curriculum starts at the fractions saved in the
    checkpoint it starts from (here set to 0.6 forward and 0.3 yaw), without it at curriculum_start
    (0.1); a checkpoint without a curriculum is refused in one line."""
    from scheetah import checkpoint

    src = checkpoint.load(newest_checkpoint(finished_run))
    src["infos"]["curriculum"] = {"lin_fraction": 0.6, "ang_fraction": 0.3}
    checkpoint.save(src, tmp_path / "model_3.pt")
    reached, start = {}, str(tmp_path / "model_3.pt")
    for name, extra in (("carried", ["--set", "init_curriculum=true"]), ("fresh", [])):
        proc = scheetah("train", "gallop", *TINY, "--iterations", "1", "--init-from", start,
                        "--log-dir", name, *extra, cwd=tmp_path)  # fmt: skip
        assert proc.returncode == 0, proc.stderr[-1500:]
        run = tmp_path / run_dir_of(proc.stdout)
        reached[name] = torch.load(run / "model_0.pt", weights_only=True)["infos"]["curriculum"]
    assert (reached["carried"]["lin_fraction"], reached["carried"]["ang_fraction"]) == (0.6, 0.3)
    assert reached["fresh"]["lin_fraction"] == pytest.approx(0.1)
    del src["infos"]["curriculum"]
    checkpoint.save(src, tmp_path / "model_4.pt")
    start = str(tmp_path / "model_4.pt")
    bad = scheetah("train", "gallop", *TINY, "--iterations", "1", "--init-from", start,
                   "--set", "init_curriculum=true", "--log-dir", "runs3", cwd=tmp_path)  # fmt: skip
    assert bad.returncode == 2 and "holds no curriculum" in bad.stderr.strip().splitlines()[-1]
