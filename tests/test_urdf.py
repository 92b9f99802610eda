"""The URDF of each variant agrees with its MJCF, checked by loading both in their engines."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from scheetah.robot import build, spec

pybullet = pytest.importorskip("pybullet")


@pytest.fixture(params=spec.VARIANTS)
def variant(request) -> str:
    return request.param


def _bullet(urdf_path: str):
    client = pybullet.connect(pybullet.DIRECT)
    body = pybullet.loadURDF(urdf_path, flags=pybullet.URDF_USE_INERTIA_FROM_FILE, physicsClientId=client)
    return client, body


def test_urdf_matches_mjcf(variant, tmp_path):
    path = tmp_path / f"{variant}.urdf"
    path.write_text(build.robot_urdf(variant))
    client, body = _bullet(str(path))
    try:
        n = pybullet.getNumJoints(body, physicsClientId=client)
        mass = sum(pybullet.getDynamicsInfo(body, i, physicsClientId=client)[0] for i in range(-1, n))
        frames, axes, ranges = {}, {}, {}
        revolute = []
        for i in range(n):
            info = pybullet.getJointInfo(body, i, physicsClientId=client)
            name = info[1].decode()
            if info[2] == pybullet.JOINT_REVOLUTE:
                revolute.append(name)
                state = pybullet.getLinkState(body, i, computeForwardKinematics=1, physicsClientId=client)
                frames[name] = np.array(state[4])
                # pybullet gives the axis in the child's inertial frame: turn it into world axes
                rot = np.array(pybullet.getMatrixFromQuaternion(state[1])).reshape(3, 3)
                axes[name] = rot @ np.array(info[13])
                ranges[name] = (info[8], info[9])
    finally:
        pybullet.disconnect(client)

    model = build.load_model(variant)
    data = mujoco.MjData(model)
    data.qpos[:7] = [0, 0, 0, 1, 0, 0, 0]  # base frame at the origin, every joint at zero
    mujoco.mj_kinematics(model, data)
    assert mass == pytest.approx(sum(model.body_mass), abs=1e-6)
    assert sorted(revolute) == sorted(spec.joint_names(variant))
    for name, pos in frames.items():
        assert pos == pytest.approx(data.xanchor[model.joint(name).id], abs=1e-5), name
        assert axes[name] == pytest.approx(data.xaxis[model.joint(name).id], abs=1e-5), name
        assert ranges[name] == pytest.approx(tuple(model.joint(name).range)), name
    # the spine sits where the reference puts it: front to rear hip axes 0.373 m apart
    assert frames["FL_hip"][0] - frames["RL_hip"][0] == pytest.approx(0.373, abs=5e-4)
    assert frames["FL_thigh"][0] - frames["RL_thigh"][0] == pytest.approx(0.539, abs=5e-4)
