"""`scheetah train` end to end on tiny runs: files, export, resume after SIGKILL, signals, bad input."""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import torch

from scheetah.tasks import TASKS, make_task
from scheetah.train import overrides
from scheetah.train.run import config_from_dict, config_to_dict, newest_checkpoint

TINY = [
    "--num-envs",
    "16",
    "--set",
    "ppo.hidden_dims=16,16",
    "--set",
    "ppo.num_steps_per_env=8",
    "--no-progress",
]


def scheetah(*args: str, cwd: Path, timeout: float = 300) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "scheetah.cli", *args],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=timeout,
    )


def run_dir_of(proc_out: str) -> Path:
    line = next(x for x in proc_out.splitlines() if x.startswith("run: "))
    return Path(line[5:])


@pytest.fixture(scope="module")
def finished_run(tmp_path_factory) -> Path:
    tmp = tmp_path_factory.mktemp("train")
    proc = scheetah(
        "train", "gallop", *TINY, "--iterations", "3", "--save-interval", "1", "--log-dir", "runs", cwd=tmp
    )
    assert proc.returncode == 0, proc.stderr[-2000:]
    return tmp / run_dir_of(proc.stdout)


def test_run_directory_holds_everything(finished_run):
    assert (finished_run / "config.json").is_file()
    assert list(finished_run.glob("events.out.tfevents.*"))
    assert sorted(p.name for p in finished_run.glob("model_*.pt")) == [
        "model_0.pt",
        "model_1.pt",
        "model_2.pt",
    ]
    assert not list(finished_run.glob("*.tmp*"))  # atomic writes leave nothing behind
    desc = json.loads((finished_run / "exported" / "policy.json").read_text())
    assert (
        desc["robot"] == "spine"
        and len(desc["joint_order"]) == 15
        and desc["control_dt"] == pytest.approx(0.02)
    )
    assert desc["observation"]["size"] == 57 and desc["default_joint_pos"][1] == pytest.approx(0.8)
    assert not (finished_run / "exported" / "policy.onnx.data").exists()  # one self-contained file


def test_onnx_matches_the_torch_policy(finished_run):
    import onnxruntime as ort

    from scheetah.envs.locomotion import LocomotionEnv
    from scheetah.train.run import Runner

    cfg = config_from_dict(json.loads((finished_run / "config.json").read_text()))
    runner = Runner(LocomotionEnv(cfg.env), cfg, log_dir=None)
    runner.load(str(newest_checkpoint(finished_run)))
    obs = runner.env.get_observations()
    expected = runner.get_inference_policy()(obs).detach().numpy()
    session = ort.InferenceSession(str(finished_run / "exported" / "policy.onnx"))
    got = session.run(None, {"obs": obs["policy"].numpy()})[0]  # any batch size
    assert got.shape == (16, 15)
    assert np.allclose(got, expected, atol=1e-5)


def test_config_round_trips_for_every_task():
    for task in TASKS:
        for robot in ("spine", "rigid"):
            cfg = make_task(task, robot)
            again = config_from_dict(config_to_dict(cfg))
            assert config_to_dict(again) == config_to_dict(cfg)
    assert "spine_undulation" not in make_task("gallop", "rigid").env.rewards
    assert "spine_steering" in make_task("turn", "spine").env.rewards


def test_overrides_reach_any_field():
    cfg = make_task("gallop", "spine")
    overrides.apply(cfg, "env.commands.lin_vel_x=0,4")
    overrides.apply(cfg, "ppo.hidden_dims=512,256,128")
    overrides.apply(cfg, "env.rewards.gallop_gait.weight=2.5")
    overrides.apply(cfg, "env.rewards.feet_air_time.params.threshold=0.1")
    overrides.apply(cfg, "env.randomization.push=false")
    assert cfg.env.commands.lin_vel_x == (0.0, 4.0) and cfg.ppo.hidden_dims == (512, 256, 128)
    assert cfg.env.rewards["gallop_gait"].weight == 2.5
    assert cfg.env.rewards["feet_air_time"].params["threshold"] == 0.1 and cfg.env.randomization.push is False
    # a keyword the term's function defaults, absent from its params until set
    overrides.apply(cfg, "env.rewards.spine_undulation.params.alpha=0.03")
    assert cfg.env.rewards["spine_undulation"].params == {"alpha": 0.03}
    overrides.apply(cfg, "env.armature=0")  # an optional number, unset by default
    assert cfg.env.armature == 0.0 and isinstance(cfg.env.armature, float)
    overrides.apply(cfg, "env.armature=none")
    assert cfg.env.armature is None
    overrides.apply(cfg, "ppo.floor_joints=hip,roll_spine")  # an empty tuple by default: names
    assert cfg.ppo.floor_joints == ("hip", "roll_spine")
    for bad in ("env.nothing=1", "ppo.learning_rate=fast", "env.rewards.nope.weight=1", "noequals",
                "env.armature=light", "env.rewards.spine_undulation.params.beta=1"):  # fmt: skip
        with pytest.raises(ValueError, match="--set"):
            overrides.apply(cfg, bad)


def test_resume_after_sigkill_loses_at_most_one_save_interval(tmp_path):
    args = ["train", "gallop", *TINY, "--iterations", "30", "--save-interval", "2", "--log-dir", "runs"]
    proc = subprocess.Popen(
        [sys.executable, "-m", "scheetah.cli", *args],
        cwd=tmp_path,
        stdout=subprocess.PIPE,
        stderr=subprocess.DEVNULL,
        text=True,
    )
    run = tmp_path / run_dir_of(proc.stdout.readline())
    deadline = time.time() + 240
    while not (run / "model_4.pt").exists():
        assert time.time() < deadline and proc.poll() is None
        time.sleep(0.05)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    newest = newest_checkpoint(run)
    saved = torch.load(newest, weights_only=True)
    assert saved["iter"] >= 4  # at most one save interval (2 iterations) was lost
    resumed = scheetah("train", "gallop", "--resume", str(run), "--no-progress", cwd=tmp_path)
    assert resumed.returncode == 0, resumed.stderr[-2000:]
    assert f"resuming from {newest.name}: iteration {saved['iter'] + 1} of 30" in resumed.stdout
    final = torch.load(run / "model_29.pt", weights_only=True)
    assert final["iter"] == 29
    # training state continued rather than restarted: the observation normaliser kept counting
    key = next(k for k in saved["actor_state_dict"] if k.endswith("count"))
    per_iteration = 16 * 8
    assert (
        final["actor_state_dict"][key] - saved["actor_state_dict"][key]
        == (29 - saved["iter"]) * per_iteration
    )
    assert final["infos"]["curriculum"]["lin_fraction"] >= saved["infos"]["curriculum"]["lin_fraction"]


def test_sigterm_saves_and_exits(tmp_path):
    args = ["train", "gallop", *TINY, "--iterations", "1000", "--save-interval", "500", "--log-dir", "runs"]
    proc = subprocess.Popen(
        [sys.executable, "-m", "scheetah.cli", *args],
        cwd=tmp_path,
        stdout=subprocess.PIPE,
        stderr=subprocess.DEVNULL,
        text=True,
    )
    run = tmp_path / run_dir_of(proc.stdout.readline())
    deadline = time.time() + 240
    while not (run / "model_0.pt").exists():
        assert time.time() < deadline and proc.poll() is None
        time.sleep(0.05)
    time.sleep(1.0)
    proc.send_signal(signal.SIGTERM)
    out, _ = proc.communicate(timeout=120)
    assert proc.returncode == 130 and "--resume" in out
    newest = newest_checkpoint(run)
    assert newest.name != "model_0.pt"  # the interrupted iteration was saved on the signal


def test_resume_may_change_the_thread_count_and_compilation(finished_run, tmp_path):
    """Threads split the same batch across cores and compilation runs the same networks faster;
    both on a resume must reach the run (--threads was once ignored, and a resumed run took both
    cores from a second training)."""
    assert json.loads((finished_run / "config.json").read_text())["ppo"]["compile"] is False
    proc = scheetah(
        "train", "gallop", "--resume", str(finished_run), "--threads", "1", "--compile", "--print-config",
        cwd=tmp_path,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr[-1500:]
    cfg = json.loads(proc.stdout)
    assert cfg["env"]["threads"] == 1 and cfg["ppo"]["compile"] is True


def test_bad_input_one_line_exit_2_nothing_overwritten(finished_run, tmp_path):
    def check(*args):
        proc = scheetah(*args, cwd=tmp_path)
        lines = proc.stderr.strip().splitlines()
        assert proc.returncode == 2 and len(lines) == 1 and "error" in lines[0], (args, proc.stderr[-1500:])
        return lines[0]

    check("train", "sprint")
    check("train", "gallop", "--robot", "tripod")
    check("train", "gallop", "--num-envs", "0", "--log-dir", "runs")
    check("train", "gallop", "--set", "env.nothing=1", "--log-dir", "runs")
    check("train", "gallop", "--resume", str(tmp_path / "nowhere"))
    # a run of the other variant: the checkpoint says spine, the resumed config says rigid
    other = tmp_path / "other"
    shutil.copytree(finished_run, other)
    cfg = json.loads((other / "config.json").read_text())
    cfg["env"]["robot"] = "rigid"
    cfg["env"]["rewards"].pop("spine_undulation")
    (other / "config.json").write_text(json.dumps(cfg))
    assert "spine" in check("train", "gallop", "--resume", str(other), "--iterations", "9")
    # a resumed run keeps its config: flags that would change it are refused by name
    assert "--num-envs" in check("train", "gallop", "--resume", str(finished_run), "--num-envs", "8")
    assert "--seed" in check("train", "gallop", "--resume", str(finished_run), "--seed", "0")  # 0 is a value
    # no checkpoint readable: refused, and every one left as it was
    broken = tmp_path / "broken"
    shutil.copytree(finished_run, broken)
    for path in broken.glob("model_*.pt"):
        path.write_bytes(b"not a checkpoint")
    assert "none of its checkpoints is readable" in check(
        "train", "gallop", "--resume", str(broken), "--iterations", "9"
    )
    assert {p.read_bytes() for p in broken.glob("model_*.pt")} == {b"not a checkpoint"}
    assert not (tmp_path / "runs").exists()  # refused runs created nothing


@pytest.mark.skipif(
    shutil.which("torchrun", path=os.path.dirname(sys.executable)) is None, reason="no torchrun"
)
def test_torchrun_two_processes_on_cpu(tmp_path):
    torchrun = shutil.which("torchrun", path=os.path.dirname(sys.executable))
    proc = subprocess.run(
        [torchrun, "--nproc_per_node=2", "-m", "scheetah.cli", "train", "gallop", *TINY, "--num-envs", "8",
         "--iterations", "2", "--log-dir", "runs"],
        cwd=tmp_path, capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr[-2000:]
    runs = list((tmp_path / "runs").iterdir())
    assert len(runs) == 1  # rank 0 alone writes the run directory
    summary = json.loads((runs[0] / "summary.json").read_text())
    assert summary["steps"] == 2 * 8 * 8 * 2  # both processes' robots counted
    assert (runs[0] / "model_1.pt").exists() and (runs[0] / "exported" / "policy.onnx").exists()


@pytest.mark.parametrize("task", sorted(TASKS))
@pytest.mark.parametrize("robot", ["spine", "rigid"])
def test_every_task_trains_for_both_robots(task, robot, tmp_path):
    from scheetah.train.run import train

    cfg = make_task(task, robot)
    cfg.iterations, cfg.env.num_envs, cfg.env.threads = 2, 8, 1
    cfg.ppo.hidden_dims, cfg.ppo.num_steps_per_env = (16,), 8
    out = train(cfg, tmp_path, show_progress=False)
    desc = json.loads((out / "policy.json").read_text())
    assert desc["task"] == task and desc["robot"] == robot
    assert len(desc["joint_order"]) == (15 if robot == "spine" else 12)


def test_export_makes_a_policy_folder_from_any_checkpoint(finished_run, tmp_path):
    """`scheetah export` writes everything a shipped policy folder holds, for the checkpoint asked for,
    and its ONNX gives that checkpoint's actions (not the newest one's)."""
    import onnxruntime as ort

    from scheetah.envs.locomotion import LocomotionEnv
    from scheetah.train.run import Runner

    out = tmp_path / "gallop-spine"
    proc = scheetah("export", str(finished_run), "--checkpoint", str(finished_run / "model_1.pt"),
                    "--out", str(out), cwd=tmp_path)  # fmt: skip
    assert proc.returncode == 0, proc.stderr[-1500:]
    names = {p.name for p in out.iterdir()}
    assert {"policy.onnx", "policy.json", "model_1.pt", "config.json", "commands.txt", "curves.png"} <= names
    desc = json.loads((out / "policy.json").read_text())
    assert desc["checkpoint"] == "model_1.pt" and desc["iteration"] == 1
    assert "scheetah train gallop --num-envs 16" in (out / "commands.txt").read_text()
    cfg = config_from_dict(json.loads((finished_run / "config.json").read_text()))
    runner = Runner(LocomotionEnv(cfg.env), cfg, log_dir=None)
    runner.load(str(finished_run / "model_1.pt"))
    obs = runner.env.get_observations()
    expected = runner.get_inference_policy()(obs).detach().numpy()
    got = ort.InferenceSession(str(out / "policy.onnx")).run(None, {"obs": obs["policy"].numpy()})[0]
    assert np.allclose(got, expected, atol=1e-5)
    # a folder holding another checkpoint is not overwritten
    again = scheetah("export", str(finished_run), "--out", str(out), cwd=tmp_path)
    assert again.returncode == 2 and "another checkpoint" in again.stderr


def test_a_run_directory_is_exported_again_when_it_has_a_newer_checkpoint(finished_run, tmp_path):
    from scheetah.policy import Policy

    run = tmp_path / "run"
    shutil.copytree(finished_run, run)
    shutil.rmtree(run / "exported")  # a run stopped by a signal has checkpoints and no export
    assert Policy(run).desc["checkpoint"] == "model_2.pt"
    shutil.copy(run / "model_2.pt", run / "model_7.pt")  # training went on
    assert Policy(run).desc["checkpoint"] == "model_7.pt"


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
    cfg_r.env.num_envs = 2
    rigid = Runner(LocomotionEnv(cfg_r.env), cfg_r, log_dir=None)
    rigid.restore(newest_checkpoint(rigid_run))
    cfg_s = make_task("gallop", "spine")
    overrides.apply(cfg_s, "ppo.hidden_dims=16,16")  # the tiny run's network
    cfg_s.env.num_envs, cfg_s.init_from_rigid, cfg_s.init_spine_std = 2, True, 0.3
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
