"""examples/run_policy.py (mujoco, onnxruntime and numpy only) runs a shipped policy as fast as the
project's own measurement of the same run."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from scheetah.cli import main

REPO = Path(__file__).resolve().parents[1]
SCRIPT = REPO / "examples" / "run_policy.py"
POLICY = REPO / "policies" / "gallop-spine"
SECONDS, VX, ACCEL = 8.0, 3.0, 2.0


def example(model: Path, policy: Path) -> dict:
    """The script in a fresh interpreter, as a user runs it."""
    args = ["--model", str(model), "--policy", str(policy), "--vx", str(VX), "--seconds", str(SECONDS)]
    proc = subprocess.run([sys.executable, str(SCRIPT), *args, "--accel", str(ACCEL)], capture_output=True,
                          text=True, timeout=120, check=True)  # fmt: skip
    return json.loads(proc.stdout.splitlines()[0])


@pytest.fixture(scope="module")
def model(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("model") / "spine.xml"
    assert main(["model", "export", "--robot", "spine", "--format", "mjcf", "--out", str(path)]) == 0
    return path


@pytest.fixture(scope="module")
def project_speed() -> float:
    """``eval track``'s measurement of one robot (the second half of the run) without observation
    noise, which the example does not add."""
    from scheetah.eval.rollout import eval_env, run
    from scheetah.policy import Policy

    policy = Policy(POLICY)
    env = eval_env(policy, 1, SECONDS, VX, 0.0, 0.0, ACCEL, threads=1, observation_noise=False)
    trace = run(policy, env, SECONDS)
    assert not trace.fell.any()
    return float(trace.vx[len(trace.t) // 2 :].mean())


def test_the_example_runs_as_fast_as_the_project_measures(model, project_speed):
    result = example(model, POLICY)
    assert result["steps"] == 400 and result["upright_min"] > 0.5
    assert project_speed > 2.5  # the policy gallops: the comparison is not of two robots standing
    # the same physics, to the observations' float rounding (3.2009503 against 3.2009503 m/s here);
    # with the inverse weights of the file's armature left in the model it ran 3.2006782
    assert result["mean_vx"] == pytest.approx(project_speed, rel=1e-5)


def test_the_example_reads_the_solver_and_base_body_of_newer_policy_files(model, project_speed, tmp_path):
    """Files exported from now on record the solver settings and the base body; the example applies
    them (here the same values as the model's, so the same run)."""
    from scheetah.eval.rollout import eval_env
    from scheetah.policy import Policy
    from scheetah.train.run import policy_description

    folder = tmp_path / "gallop-spine"
    shutil.copytree(POLICY, folder)
    desc = json.loads((folder / "policy.json").read_text())
    env = eval_env(Policy(POLICY), 1, 1.0, VX, 0.0, 0.0, ACCEL, threads=1)
    fresh = policy_description(env, "gallop")
    assert fresh["base_body"] == "trunk_front" and fresh["solver"]["integrator"] == "implicitfast"
    desc |= {k: fresh[k] for k in ("base_body", "solver", "observation_notes")}
    (folder / "policy.json").write_text(json.dumps(desc))
    assert example(model, folder)["mean_vx"] == pytest.approx(project_speed, rel=1e-5)


def test_the_example_needs_only_mujoco_onnxruntime_and_numpy():
    import ast

    tree = ast.parse(SCRIPT.read_text())
    names = {a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
    names |= {n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)}
    third_party = {name.split(".")[0] for name in names} - set(sys.stdlib_module_names) - {"__future__"}
    assert third_party == {"mujoco", "numpy", "onnxruntime"}
