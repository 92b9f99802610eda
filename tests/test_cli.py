"""The command line as a user meets it: export files that load alone, and one-line errors."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import mujoco
import pytest

from scheetah.cli import main
from scheetah.robot.files import model_files

REPO = Path(__file__).resolve().parents[1]


def run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "scheetah.cli", *args], capture_output=True, text=True, timeout=120
    )


@pytest.mark.parametrize("robot,nu", [("spine", 15), ("rigid", 12)])
def test_export_mjcf_loads_alone(tmp_path, robot, nu):
    out = tmp_path / "elsewhere" / f"{robot}.xml"
    assert main(["model", "export", "--robot", robot, "--format", "mjcf", "--out", str(out)]) == 0
    model = mujoco.MjModel.from_xml_path(str(out))
    assert model.nu == nu and model.geom("floor") is not None
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    mujoco.mj_step(model, data, nstep=100)
    assert sum(w.number for w in data.warning) == 0


@pytest.mark.parametrize("robot,revolute", [("spine", 15), ("rigid", 12)])
def test_export_urdf_loads_in_pybullet(tmp_path, robot, revolute):
    pybullet = pytest.importorskip("pybullet")
    out = tmp_path / f"{robot}.urdf"
    assert main(["model", "export", "--robot", robot, "--format", "urdf", "--out", str(out)]) == 0
    client = pybullet.connect(pybullet.DIRECT)
    try:
        body = pybullet.loadURDF(str(out), physicsClientId=client)
        kinds = [
            pybullet.getJointInfo(body, i, physicsClientId=client)[2]
            for i in range(pybullet.getNumJoints(body, physicsClientId=client))
        ]
        assert kinds.count(pybullet.JOINT_REVOLUTE) == revolute
    finally:
        pybullet.disconnect(client)


def test_bad_input_is_one_line_exit_2(tmp_path):
    for args in (
        ["model", "export", "--robot", "tripod", "--out", str(tmp_path / "x.xml")],
        ["model", "export", "--format", "sdf", "--out", str(tmp_path / "x.xml")],
        ["model", "export", "--out", str(tmp_path)],  # a directory
        ["render", "--robot", "tripod"],
        ["render", "--fps", "0", "--out", str(tmp_path / "r")],
        ["fly"],
        ["eval", "speed", "--trials", "0"],
        ["eval", "figure8", "--speeds", "a,b"],
        ["eval", "track", "--policy", str(tmp_path / "nowhere")],
        ["eval", "speed", "--engine", "ode"],
        ["eval", "figure8", "--engine", "bullet"],  # MuJoCo only, as in the paper
        ["eval", "righting", "--robot", "tripod"],
        ["eval", "righting", "--robot", "rigid", "--policy", "policies/gallop-spine"],  # the other robot's
        ["export", str(tmp_path / "no-run"), "--out", str(tmp_path / "p")],
    ):
        proc = run(*args)
        assert proc.returncode == 2, args
        lines = proc.stderr.strip().splitlines()
        assert len(lines) == 1 and "error" in lines[0], (args, proc.stderr)
        assert "Traceback" not in proc.stderr
    assert not (tmp_path / "x.xml").exists()


def test_every_subcommand_has_help(capsys):
    proc = run("--help")  # the real console entry once
    assert proc.returncode == 0 and "usage: scheetah" in proc.stdout
    commands = [["render"], ["bench"], ["train"], ["play"], ["curves"], ["eval"], ["model"], ["export"],
                ["model", "export"], ["model", "info"], ["model", "write"], ["eval", "speed"],
                ["eval", "turn"], ["eval", "figure8"], ["eval", "righting"], ["eval", "all"],
                ["eval", "track"]]  # fmt: skip
    for args in commands:
        with pytest.raises(SystemExit) as exit_info:
            main([*args, "--help"])
        assert exit_info.value.code == 0, args
        out = capsys.readouterr().out
        assert out.startswith(f"usage: scheetah {' '.join(args)}"), args
        assert "%%" not in out, args  # descriptions are not %-formatted: a doubled % shows as such


def test_committed_models_are_generated_from_the_spec():
    """models/ is derived: edit src/scheetah/robot/spec.py, then run `scheetah model write`."""
    files = model_files()
    for robot in ("spine", "rigid"):  # each folder as Menagerie's: scene, MJCF, URDF and a README
        folder = f"scheetah_{robot}"
        names = {"scene.xml", f"{folder}.xml", f"{folder}.urdf", "README.md"}
        assert {f"{folder}/{n}" for n in names} <= set(files), folder
    assert "19.72 kg" in files["scheetah_spine/README.md"]
    for rel, text in files.items():
        path = REPO / "models" / rel
        assert path.exists(), f"{path} missing: run `scheetah model write`"
        assert path.read_text() == text, f"{path} is stale: run `scheetah model write`"


def test_committed_scene_loads_by_include():
    for robot in ("spine", "rigid"):
        model = mujoco.MjModel.from_xml_path(str(REPO / "models" / f"scheetah_{robot}" / "scene.xml"))
        assert model.nkey == 1


def test_errors_name_the_whole_subcommand(tmp_path, capsys):
    for args, prefix in (
        (["eval", "track", "--policy", str(tmp_path / "nowhere")], "scheetah eval track: error: "),
        (["model", "export", "--out", str(tmp_path)], "scheetah model export: error: "),
        (["export", str(tmp_path / "no-run"), "--out", str(tmp_path / "p")], "scheetah export: error: "),
    ):
        assert main(args) == 2, args
        assert capsys.readouterr().err.startswith(prefix), args
