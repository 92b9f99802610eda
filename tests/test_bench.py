"""`scheetah bench` on a tiny batch: every row is measured and the JSON is flat and numeric."""

from __future__ import annotations

import json

from scheetah.cli import main
from scheetah.peers import measure_mujoco_warp


def test_bench_writes_flat_json(tmp_path, capsys):
    out = tmp_path / "bench.json"
    args = ["bench", "--num-envs", "8", "--seconds", "0.05", "--naive-envs", "4", "--train-iterations", "1"]
    assert main([*args, "--hidden-dims", "16,16", "--no-peers", "--json", str(out)]) == 0
    result = json.loads(out.read_text())
    for key in ("num_envs", "threads", "ceiling", "env", "naive", "train"):
        assert isinstance(result[key], int | float) and result[key] > 0, key
    assert result["num_envs"] == 8
    assert result["ceiling"] == max(result["ceiling_rollout"], result["ceiling_batch"])
    assert result["env/ceiling"] == result["env"] / result["ceiling"]
    assert result["env/naive"] == result["env"] / result["naive"]
    # the env's physics alone runs faster than the whole env step, which adds the env's own work
    assert result["env"] < result["env_physics"] and result["env/env_physics"] < 1
    printed = capsys.readouterr().out
    assert "env/ceiling" in printed and "physics steps/s" in printed


def test_bench_rejects_bad_sizes(capsys):
    assert main(["bench", "--num-envs", "0"]) == 2
    assert main(["bench", "--hidden-dims", "a,b"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 2 and all("error" in line for line in err)


def test_peer_row_never_raises():
    result = measure_mujoco_warp("spine", nworld=0)
    assert "error" in result  # nworld 0 is refused with a reason, not an exception
