"""The robot model, proven menagerie-style: every test here fails on a wrong model."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from scheetah.robot import build, spec

VARIANTS = spec.VARIANTS


def warnings(data: mujoco.MjData) -> int:
    return int(sum(w.number for w in data.warning))


def steps(model: mujoco.MjModel, seconds: float) -> int:
    """Physics steps of the model's own time step in ``seconds``."""
    return round(seconds / model.opt.timestep)


def home(model: mujoco.MjModel, height: float | None = None) -> mujoco.MjData:
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    if height is not None:
        data.qpos[2] = height
    mujoco.mj_forward(model, data)
    return data


@pytest.fixture(scope="module", params=VARIANTS)
def variant(request) -> str:
    return request.param


@pytest.fixture(scope="module")
def model(variant: str) -> mujoco.MjModel:
    return build.load_model(variant)


def test_random_targets_two_seconds_no_warnings(model):
    rng = np.random.default_rng(0)
    data = home(model)
    lo, hi = model.actuator_ctrlrange.T
    for _ in range(100):  # a new target every 20 ms (the policy rate) for 2 s
        data.ctrl[:] = rng.uniform(lo, hi)
        mujoco.mj_step(model, data, nstep=steps(model, 0.02))
    assert warnings(data) == 0
    assert np.isfinite(data.qpos).all() and np.isfinite(data.qvel).all()
    assert data.time == pytest.approx(2.0)


def test_mass_counts_names(model, variant):
    assert sum(model.body_mass) == pytest.approx(19.76, abs=0.3)
    names = spec.joint_names(variant)
    assert model.nu == (15 if variant == "spine" else 12) == len(names)
    assert [model.actuator(i).name for i in range(model.nu)] == list(names)
    hinges = [
        model.joint(i).name for i in range(model.njnt) if model.jnt_type[i] == mujoco.mjtJoint.mjJNT_HINGE
    ]
    assert sorted(hinges) == sorted(names)
    assert model.njnt == model.nu + 1  # plus the free joint of the base
    assert model.nq == 7 + model.nu and model.nv == 6 + model.nu


def test_both_variants_same_mass_same_bodies():
    spine, rigid = build.load_model("spine"), build.load_model("rigid")
    assert sum(spine.body_mass) == pytest.approx(sum(rigid.body_mass), abs=1e-9)
    assert spine.nbody == rigid.nbody


def test_joint_ranges_and_axes(model):
    expected_axis = {
        "hip": (1, 0, 0),
        "thigh": (0, 1, 0),
        "calf": (0, 1, 0),
        "yaw_spine": (0, 0, 1),
        "pitch_spine": (0, 1, 0),
        "roll_spine": (1, 0, 0),
    }
    expected_range = {
        "hip": (-1.5, 1.5),
        "thigh": (-2.0, 2.2),
        "calf": (-2.2, -0.7),
        "yaw_spine": (-1.0, 1.0),
        "pitch_spine": (-1.5, 1.5),
        "roll_spine": (-2.0, 2.0),
    }
    for i in range(model.nu):
        name = model.actuator(i).name
        key = name if name.endswith("_spine") else name.split("_")[1]
        j = model.joint(name)
        assert tuple(j.axis) == expected_axis[key], name
        assert tuple(j.range) == pytest.approx(expected_range[key]), name
        assert model.jnt_limited[j.id]
        # ctrl is a target angle: its range is the joint's range
        assert tuple(model.actuator_ctrlrange[i]) == pytest.approx(expected_range[key]), name


def _parent(model, body: str) -> str:
    return model.body(model.body_parentid[model.body(body).id]).name


def _ancestors(model, body: str) -> list[str]:
    out, b = [], model.body(body).id
    while b:
        b = model.body_parentid[b]
        out.append(model.body(b).name)
    return out


def test_spine_tree_order():
    model = build.load_model("spine")
    owner = {
        model.joint(n).name: model.body(model.jnt_bodyid[model.joint(n).id]).name for n in spec.SPINE_JOINTS
    }
    assert _parent(model, owner["yaw_spine"]) == "trunk_front"
    assert _parent(model, owner["pitch_spine"]) == owner["yaw_spine"]
    assert _parent(model, owner["roll_spine"]) == owner["pitch_spine"]
    assert owner["roll_spine"] == "trunk_rear"
    for leg in ("FL", "FR"):
        assert _parent(model, f"{leg}_hip_link") == "trunk_front"
    for leg in ("RL", "RR"):
        assert _parent(model, f"{leg}_hip_link") == "trunk_rear"
        assert {"yaw_link", "pitch_link"} <= set(_ancestors(model, f"{leg}_hip_link"))


def test_rigid_twin_has_no_spine_joints():
    model = build.load_model("rigid")
    for name in spec.SPINE_JOINTS:
        with pytest.raises(KeyError):
            model.joint(name)
    # welded: the rear trunk keeps its pose relative to the front whatever the legs do
    data = home(model, height=1.0)
    rel0 = data.xmat[model.body("trunk_front").id].reshape(3, 3).T @ data.xmat[
        model.body("trunk_rear").id
    ].reshape(3, 3)
    assert rel0 == pytest.approx(np.eye(3), abs=1e-12)


def _rear_in_front(model, data):
    """Rear trunk pose in the front trunk's frame: rotation and rear-box centre."""
    f, r = model.body("trunk_front").id, model.body("trunk_rear").id
    rf = data.xmat[f].reshape(3, 3)
    rel = rf.T @ data.xmat[r].reshape(3, 3)
    centre = rf.T @ (data.geom_xpos[model.geom("trunk_rear").id] - data.xpos[f])
    return rel, centre


@pytest.mark.parametrize("joint,axis", [("yaw_spine", 2), ("pitch_spine", 1), ("roll_spine", 0)])
def test_spine_joint_turns_rear_about_its_axis(joint, axis):
    model = build.load_model("spine")
    data = home(model, height=1.0)
    _, centre0 = _rear_in_front(model, data)
    angle = 0.3
    data.qpos[model.joint(joint).qposadr[0]] = angle
    mujoco.mj_kinematics(model, data)
    rel, centre = _rear_in_front(model, data)
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, rel.ravel())
    rotvec = np.zeros(3)
    mujoco.mju_quat2Vel(rotvec, quat, 1.0)
    expected = np.zeros(3)
    expected[axis] = angle
    assert rotvec == pytest.approx(expected, abs=1e-9)
    # the signs the spec's docstring states, in words
    if joint == "yaw_spine":  # positive: the rear end swings right (-y)
        assert centre[1] < centre0[1] - 0.05
    if joint == "pitch_spine":  # positive: the rear end rises (extension)
        assert centre[2] > centre0[2] + 0.05
    if joint == "roll_spine":  # positive: the rear trunk's left side goes up
        assert rel[2, 1] == pytest.approx(np.sin(angle))


def test_actuator_drives_joint_toward_target_with_sign():
    """A raised target for every joint makes that joint accelerate positively (robot in the air)."""
    model = build.load_model("spine")
    for i in range(model.nu):
        data = home(model, height=1.5)
        j = model.joint(model.actuator(i).name)
        q0 = data.qpos[j.qposadr[0]]
        data.ctrl[i] = min(q0 + 0.3, model.actuator_ctrlrange[i, 1])
        mujoco.mj_step(model, data, nstep=steps(model, 0.05))
        assert data.qpos[j.qposadr[0]] > q0 + 0.02, model.actuator(i).name


@pytest.mark.parametrize(
    "joint,stall,no_load", [("FL_calf", 33.5, 21.0), ("RR_hip", 33.5, 21.0), ("yaw_spine", 50.0, 30.0)]
)
def test_torque_speed_line(joint, stall, no_load):
    """Available torque falls linearly from stall at rest to zero at the no-load speed."""
    model = build.load_model("spine")
    aid = model.actuator(joint).id
    jid = model.joint(joint).id

    def torque(speed: float, error: float = 1.0) -> float:
        data = home(model, height=1.5)
        data.qvel[model.jnt_dofadr[jid]] = speed
        data.ctrl[aid] = data.qpos[model.jnt_qposadr[jid]] + error
        mujoco.mj_forward(model, data)
        return float(data.actuator_force[aid])

    assert torque(0.0) == pytest.approx(stall, rel=0.01)  # PD asks for more; the motor gives stall
    assert torque(no_load / 2) == pytest.approx(stall / 2, rel=0.01)
    assert torque(no_load) == pytest.approx(0.0, abs=0.01 * stall)
    assert torque(-no_load / 2) == pytest.approx(stall, rel=0.01)  # braking is capped at the peak
    # small errors: the PD law kp e - kd qdot, below the line
    kp, kd = (150.0, 3.0) if joint.endswith("spine") else (80.0, 2.0)
    assert torque(1.0, error=0.05) == pytest.approx(kp * 0.05 - kd * 1.0, rel=0.01)


def test_stands_at_home(model):
    data = home(model)
    mujoco.mj_step(model, data, nstep=steps(model, 1.0))  # the legs take the weight from the keyframe
    start = data.qpos[:2].copy()
    heights = []
    for _ in range(50):  # 5 s
        mujoco.mj_step(model, data, nstep=steps(model, 0.1))
        heights.append(data.qpos[2])
        assert np.linalg.norm(data.qpos[:2] - start) < 0.05
    assert 0.36 <= min(heights) and max(heights) <= 0.45
    assert warnings(data) == 0
    feet = [data.site(f"{leg}_foot").xpos[2] for leg in spec.LEGS]
    assert max(feet) < spec.FOOT_RADIUS + 0.01  # all four feet down


def test_drop_from_two_metres_comes_to_rest(model):
    data = home(model, height=2.0)
    deepest = 0.0
    speeds = []
    for _ in range(steps(model, 4.0)):
        mujoco.mj_step(model, data)
        if data.ncon:
            deepest = min(deepest, float(data.contact.dist.min()))
        speeds.append(np.abs(data.qvel[:6]).max())
    assert warnings(data) == 0
    assert deepest > -0.03
    if data.qpos[2] < 0.2:  # it came to rest on its back or side: the trunk sensors say so
        mujoco.mj_forward(model, data)
        trunk = [data.sensordata[model.sensor(f"{g}_contact").adr[0]] for g in ("trunk_front", "trunk_rear")]
        assert max(trunk) >= 1
    assert max(speeds) > 5.0  # it really fell (about 6.3 m/s at impact)
    assert max(speeds[-steps(model, 0.2) :]) < 0.05  # and is at rest over the last 0.2 s


def test_sensors_read_the_state():
    model = build.load_model("spine")
    data = home(model)
    mujoco.mj_step(model, data, nstep=steps(model, 2.0))
    mujoco.mj_forward(model, data)  # sensors of the current state, not of the step's start

    def sensor(name):
        s = model.sensor(name)
        return data.sensordata[s.adr[0] : s.adr[0] + s.dim[0]]

    assert sensor("imu_quat") == pytest.approx(data.xquat[model.body("trunk_front").id], abs=1e-9)
    assert np.linalg.norm(sensor("imu_acc")) == pytest.approx(9.81, abs=0.3)  # standing: gravity only
    normal = [sensor(f"{leg}_contact")[1] for leg in spec.LEGS]  # found, then force (normal first)
    assert all(sensor(f"{leg}_contact")[0] >= 1 for leg in spec.LEGS)
    assert min(normal) > 20.0  # each foot carries part of 194 N
    assert sum(normal) == pytest.approx(19.72 * 9.81, rel=0.05)
    assert all(sensor(f"{g}_contact")[0] == 0 for g in spec.CONTACT_GEOMS)  # standing: feet only
    for name in spec.joint_names("spine"):
        assert sensor(f"{name}_pos")[0] == pytest.approx(data.qpos[model.joint(name).qposadr[0]])
    data = home(model, height=2.0)
    mujoco.mj_forward(model, data)
    assert all(sensor(f"{leg}_contact")[0] == 0.0 for leg in spec.LEGS)  # in the air


def test_home_keyframe_is_default_pose(model):
    data = home(model)
    assert data.qpos[2] == pytest.approx(0.40)
    for i in range(model.nu):
        name = model.actuator(i).name
        assert data.qpos[model.joint(name).qposadr[0]] == pytest.approx(spec.default_angle(name))
        assert data.ctrl[i] == pytest.approx(spec.default_angle(name))
    assert {"thigh": 0.8, "calf": -1.5, "hip": 0.0} == {
        k: spec.DEFAULT_POSE[k] for k in ("thigh", "calf", "hip")
    }


def test_contacts_only_with_floor(model):
    """Robot geoms never collide with each other: fold the legs through the body, no contacts."""
    data = home(model, height=1.5)
    rng = np.random.default_rng(1)
    lo, hi = model.jnt_range[1:].T
    for _ in range(50):
        data.qpos[7:] = rng.uniform(lo, hi)
        mujoco.mj_forward(model, data)
        assert data.ncon == 0
    floor = model.geom("floor").id
    colliding = {model.geom(i).name for i in range(model.ngeom) if model.geom_contype[i]}
    assert {"trunk_front", "trunk_rear", "FL_thigh", "RR_calf", "FL_foot"} <= colliding
    assert model.geom_conaffinity[floor] == 1 and model.geom_contype[floor] == 0


@pytest.mark.parametrize(("timestep", "calm"), [(0.005, False), (0.0025, True)])
def test_without_armature_the_calves_need_the_smaller_step(timestep, calm):
    """The reason ``EnvConfig.armature`` 0 goes with ``physics_dt`` 0.0025: holding its home pose,
    the rigid robot's joints settle with the spec's 0.01 kg m^2 at 5 ms, and with none they chatter
    there (joint speeds flip sign step to step, rad/s of noise) but settle again at 2.5 ms."""
    from scheetah.sim.batch import BatchSim

    sim = BatchSim(
        "rigid", 1, nthread=1, substeps=int(round(0.02 / timestep)), timestep=timestep, armature=0.0
    )
    sim.ctrl[:] = sim.qpos[:, sim.qadr]
    speeds = []
    for _ in range(100):  # 2 s
        sim.step()
        speeds.append(np.array(sim.qvel[0, sim.vadr]))
    spread = np.std(speeds[75:], axis=0).max()  # the last 0.5 s
    assert (spread < 0.1) if calm else (spread > 1.0)


@pytest.mark.parametrize("armature", [0.0, 0.01])
def test_an_armature_given_to_the_env_is_the_file_with_that_armature(armature):
    """The env's model with another armature (``sim.base.load_model``, as a policy's physics asks)
    steps exactly as the MJCF written with it: the compiled inverse weights, which scale the
    contact solver's regularisation, follow the armature (the spec's 0.002 compiles different
    ones, so this fails if they are left stale)."""
    from scheetah.sim.base import load_model

    given = load_model("spine", None, armature, 0)
    xml = build.scene_mjcf("spine").replace(
        f'armature="{spec.LEG_MOTOR.armature:g}"', f'armature="{armature:g}"'
    )
    written, nominal = mujoco.MjModel.from_xml_string(xml), build.load_model("spine")
    assert np.array_equal(given.dof_armature, written.dof_armature)
    assert not np.allclose(nominal.dof_invweight0, written.dof_invweight0)
    assert np.array_equal(given.dof_invweight0, written.dof_invweight0)
    runs = []
    for m in (given, written):
        d = home(m, height=0.5)
        for _ in range(steps(m, 1.0)):  # a fall onto the floor and the landing: contacts
            mujoco.mj_step(m, d)
        runs.append(d.qpos.copy())
    assert np.array_equal(runs[0], runs[1])
