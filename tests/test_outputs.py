"""What the user gives is checked before any work: output paths (a bad ``--out`` costs a second, not a
finished experiment) and the files of a policy folder. Each refusal is one line and exit code 2."""

from __future__ import annotations

import json
import shutil
import time
from pathlib import Path

import numpy as np
import pytest

from scheetah.cli import build_parser, main
from scheetah.policy import Policy, PolicyError

POLICIES = Path(__file__).resolve().parents[1] / "policies"
UNWRITABLE = "/proc/x"  # cannot be made, even by root


@pytest.fixture(scope="module", autouse=True)
def _imported():
    build_parser()  # loads every subcommand's modules, so the timings below are the commands' own


def forbid(monkeypatch, target: str) -> None:
    """Make ``target`` (``module.attr``) fail the test if anything calls it."""

    def work(*args, **kwargs):
        raise AssertionError(f"{target} ran before its outputs were checked")

    monkeypatch.setattr(target, work)


def refused(capsys, args: list[str], flag: str = "--out") -> str:
    """Run ``scheetah ARGS`` in-process; it must refuse in one line naming ``flag``, within 1 s."""
    start = time.perf_counter()
    code = main(args)
    took = time.perf_counter() - start
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert code == 2, err
    assert len(lines) == 1 and "error" in lines[0] and flag in lines[0], err
    assert took < 1.0, f"{args} took {took:.2f} s to refuse"
    return lines[0]


@pytest.mark.parametrize("experiment", ["speed", "track", "turn", "figure8", "righting"])
def test_eval_refuses_an_unwritable_out_before_simulating(experiment, capsys, monkeypatch):
    forbid(monkeypatch, f"scheetah.eval.{experiment}.evaluate")
    assert UNWRITABLE in refused(capsys, ["eval", experiment, "--out", UNWRITABLE])


def test_eval_all_refuses_an_unwritable_out_before_any_experiment(capsys, monkeypatch):
    forbid(monkeypatch, "scheetah.eval.report.run_all")
    refused(capsys, ["eval", "all", "--out", UNWRITABLE])


def test_eval_refuses_a_file_as_out(tmp_path, capsys, monkeypatch):
    forbid(monkeypatch, "scheetah.eval.track.evaluate")
    readme = tmp_path / "README.md"
    readme.write_text("mine\n")
    assert "a file is there" in refused(capsys, ["eval", "track", "--out", str(readme)])
    assert readme.read_text() == "mine\n"


def test_eval_refuses_a_folder_where_its_results_go(tmp_path, capsys, monkeypatch):
    forbid(monkeypatch, "scheetah.eval.track.evaluate")
    (tmp_path / "results.json").mkdir()
    assert "results.json" in refused(capsys, ["eval", "track", "--out", str(tmp_path)])


def test_eval_all_checks_every_experiment_folder_before_the_first(tmp_path, capsys, monkeypatch):
    """The righting folder is a file: refused before the speed experiment, which would run first."""
    for experiment in ("speed", "turn", "figure8", "righting"):
        forbid(monkeypatch, f"scheetah.eval.{experiment}.evaluate")
    (tmp_path / "righting-spine").write_text("")
    args = ["eval", "all", "--policies", str(POLICIES), "--robot", "spine", "--out", str(tmp_path)]
    assert "righting-spine" in refused(capsys, [*args, "--experiments", "speed,righting"])


def test_render_refuses_an_unwritable_out(capsys, monkeypatch):
    forbid(monkeypatch, "scheetah.render.render")
    line = refused(capsys, ["render", "--out", UNWRITABLE])
    assert "Errno" not in line


def test_render_refuses_a_file_as_out(tmp_path, capsys, monkeypatch):
    forbid(monkeypatch, "scheetah.render.render")
    (tmp_path / "README.md").write_text("")
    line = refused(capsys, ["render", "--out", str(tmp_path / "README.md")])
    assert "a file is there" in line and "Errno" not in line


def test_render_checks_its_files_before_filming(tmp_path, monkeypatch):
    """``render`` itself (the Python API) refuses before it simulates a frame."""
    from scheetah.checks import OutputError
    from scheetah.render import RenderConfig, render

    forbid(monkeypatch, "scheetah.render.simulate_frames")
    (tmp_path / "spine.png").mkdir()
    with pytest.raises(OutputError, match="spine.png"):
        render(RenderConfig(out=str(tmp_path)))


def test_bench_refuses_an_unwritable_json_before_measuring(capsys, monkeypatch):
    forbid(monkeypatch, "scheetah.bench.run")
    refused(capsys, ["bench", "--json", f"{UNWRITABLE}/y.json"], flag="--json")


def test_play_refuses_an_unwritable_out_before_recording(capsys, monkeypatch):
    forbid(monkeypatch, "scheetah.play.record")
    forbid(monkeypatch, "scheetah.play.interactive")
    refused(capsys, ["play", "--record", "--out", UNWRITABLE])


def test_model_export_refuses_a_folder_as_out(tmp_path, capsys, monkeypatch):
    forbid(monkeypatch, "scheetah.robot.scene_mjcf")
    assert "a folder is there" in refused(capsys, ["model", "export", "--out", str(tmp_path)])


@pytest.fixture
def spine_policy(tmp_path) -> Path:
    """A copy of the shipped gallop-spine policy folder (its two files)."""
    folder = tmp_path / "gallop-spine"
    folder.mkdir()
    for name in ("policy.json", "policy.onnx"):
        shutil.copy(POLICIES / "gallop-spine" / name, folder / name)
    return folder


def set_onnx_file(folder: Path, name) -> None:
    desc = json.loads((folder / "policy.json").read_text())
    desc["onnx"]["file"] = name
    (folder / "policy.json").write_text(json.dumps(desc))


def one_line_refusal(folder: Path, match: str) -> str:
    with pytest.raises(PolicyError, match=match) as caught:
        Policy(folder)
    assert "\n" not in str(caught.value)
    return str(caught.value)


def test_an_onnx_of_other_sizes_is_refused_with_both(spine_policy, tmp_path, capsys):
    shutil.copy(POLICIES / "gallop-rigid" / "policy.onnx", spine_policy / "policy.onnx")
    message = one_line_refusal(spine_policy, "takes 48 observations and gives 12 actions")
    assert "needs 57 and 15" in message
    args = ["eval", "track", "--policy", str(spine_policy), "--robots", "1", "--seconds", "1"]
    assert code_and_line(capsys, [*args, "--out", str(tmp_path / "out")])[0] == 2


def code_and_line(capsys, args: list[str]) -> tuple[int, str]:
    code = main(args)
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in lines[0], lines
    return code, lines[0]


def test_onnx_file_names_a_file_inside_the_folder(spine_policy, tmp_path):
    (spine_policy / "policy.onnx").rename(spine_policy / "other.onnx")
    set_onnx_file(spine_policy, "other.onnx")
    policy = Policy(spine_policy)  # the one policy.json names, as no policy.onnx is left
    assert policy(np.zeros((3, 57), np.float32)).shape == (3, 15)
    shutil.copy(spine_policy / "other.onnx", tmp_path / "x.onnx")  # exists, but outside
    for name in ("../x.onnx", str(tmp_path / "x.onnx"), "..", "", 7):
        set_onnx_file(spine_policy, name)
        one_line_refusal(spine_policy, "onnx.file")
    set_onnx_file(spine_policy, "missing.onnx")
    one_line_refusal(spine_policy, "missing.onnx")


@pytest.mark.parametrize("content", [b"", b"garbage", bytes(range(256)) * 8])
def test_an_onnx_that_is_not_a_model_is_one_line(spine_policy, content):
    (spine_policy / "policy.onnx").write_bytes(content)
    one_line_refusal(spine_policy, "cannot load")


@pytest.mark.parametrize(
    "change",
    [
        lambda d: "{",
        lambda d: "[1, 2]",
        lambda d: {**d, "robot": "tripod"},
        lambda d: {**d, "joint_order": 5},
        lambda d: {**d, "observation": [57]},
        lambda d: {**d, "observation": {**d["observation"], "terms": d["observation"]["terms"][::-1]}},
        lambda d: {**d, "action_scale": ["wide"] * 15},
        lambda d: {**d, "decimation": float("inf")},  # written as JSON's Infinity
        lambda d: {**d, "onnx": "policy.onnx"},
        lambda d: {**d, "default_joint_pos": [0.0] * 3},
        lambda d: {**d, "action_clip": float("nan")},
        lambda d: {**d, "motors": {"legs": d["motors"]["legs"]}},  # the spine robot's spine motor gone
        lambda d: {**d, "motors": {**d["motors"], "legs": {**d["motors"]["legs"], "kp": "stiff"}}},
    ],
)
def test_a_malformed_policy_json_is_one_line(spine_policy, change):
    desc = json.loads((spine_policy / "policy.json").read_text())
    new = change(desc)
    (spine_policy / "policy.json").write_text(new if isinstance(new, str) else json.dumps(new))
    one_line_refusal(spine_policy, "policy.json")


def test_a_policy_json_that_is_not_utf8_is_one_line(spine_policy):
    (spine_policy / "policy.json").write_bytes(b"\xff\xfe{}")
    one_line_refusal(spine_policy, "not JSON")


def test_control_dt_left_out_is_the_physics_step_times_decimation(spine_policy):
    desc = json.loads((spine_policy / "policy.json").read_text())
    del desc["control_dt"]
    (spine_policy / "policy.json").write_text(json.dumps(desc))
    assert Policy(spine_policy).desc["control_dt"] == pytest.approx(0.02)  # what the experiments read


def test_an_onnx_reading_a_file_outside_its_folder_is_refused(spine_policy, tmp_path):
    """ONNX keeps large weights in "external data" files; one named outside the policy folder is
    refused (by ONNX Runtime itself), so a policy folder cannot make the loader read other files."""
    from onnx import TensorProto, helper, numpy_helper

    (tmp_path / "secret.bin").write_bytes(bytes(57 * 15 * 4))
    weights = numpy_helper.from_array(np.zeros((57, 15), np.float32), "W")
    weights.ClearField("raw_data")
    weights.data_location = TensorProto.EXTERNAL
    for key, value in (("location", "../secret.bin"), ("offset", "0"), ("length", str(57 * 15 * 4))):
        weights.external_data.add(key=key, value=value)
    graph = helper.make_graph(
        [helper.make_node("MatMul", ["obs", "W"], ["actions"])],
        "policy",
        [helper.make_tensor_value_info("obs", TensorProto.FLOAT, ["batch", 57])],
        [helper.make_tensor_value_info("actions", TensorProto.FLOAT, ["batch", 15])],
        [weights],
    )
    model = helper.make_model(graph, opset_imports=[helper.make_opsetid("", 17)], ir_version=10)
    (spine_policy / "policy.onnx").write_bytes(model.SerializeToString())
    assert "escapes" in one_line_refusal(spine_policy, "cannot load")
