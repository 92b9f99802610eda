"""The paper's reward terms on crafted states, against numbers worked out by hand."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest
import torch

from scheetah.mdp import rewards as R
from scheetah.mdp.state import FootTimers, State
from scheetah.robot import build, spec

NAMES = spec.joint_names("spine")


def state(n: int = 1, **kw) -> State:
    a = len(NAMES)
    fields = dict(
        base_pos=torch.zeros(n, 3),
        base_quat=torch.tensor([[1.0, 0, 0, 0]]).repeat(n, 1),
        lin_vel_b=torch.zeros(n, 3),
        ang_vel_b=torch.zeros(n, 3),
        gravity_b=torch.tensor([[0.0, 0, -1]]).repeat(n, 1),
        joint_pos=torch.zeros(n, a),
        joint_vel=torch.zeros(n, a),
        default_joint_pos=torch.zeros(a),
        joint_torque=torch.zeros(n, a),
        action=torch.zeros(n, a),
        last_action=torch.zeros(n, a),
        command=torch.tensor([[2.0, 0, 0]]).repeat(n, 1),
        feet=FootTimers.zeros(n),
        foot_force=torch.zeros(n, 4),
        foot_vel=torch.zeros(n, 4, 3),
        joint_acc=torch.zeros(n, a),
        body_contact=torch.zeros(n, len(spec.CONTACT_GEOMS), dtype=torch.bool),
        friction=torch.ones(n),
        episode_time=torch.ones(n),
        dt=0.02,
        joint_names=NAMES,
    )
    fields.update(kw)
    return State(**fields)


def feet(contact, contact_time=(0, 0, 0, 0), air_time=(0, 0, 0, 0), last_air_time=(0, 0, 0, 0)) -> FootTimers:
    f = FootTimers.zeros(1)
    f.contact = torch.tensor([contact], dtype=torch.bool)
    f.contact_time = torch.tensor([contact_time], dtype=torch.float32)
    f.air_time = torch.tensor([air_time], dtype=torch.float32)
    f.last_air_time = torch.tensor([last_air_time], dtype=torch.float32)
    return f


def g(ft: FootTimers, **kw) -> float:
    return float(R.gallop_gait(state(feet=ft, **kw))[0])


def test_gait_both_feet_down():
    # front: landed 0.10 s and 0.07 s ago -> offset 0.03 = target; rear 0.05 / 0.035 -> 0.015 = target
    assert g(feet([1, 1, 1, 1], contact_time=(0.10, 0.07, 0.05, 0.035))) == pytest.approx(1.0)
    # front offset 0.08: exp(-(0.08 - 0.03)^2 / 0.01) = exp(-0.25)
    assert g(feet([1, 1, 1, 1], contact_time=(0.10, 0.02, 0.05, 0.035))) == pytest.approx(
        math.exp(-0.25), rel=1e-5
    )


def test_gait_both_feet_up_uses_predicted_landings():
    # front: landings predicted in 0.12-0.05 = 0.07 s and 0.10-0.05 = 0.05 s -> offset 0.02
    # rear: both in 0.04 s -> offset 0
    ft = feet([0, 0, 0, 0], air_time=(0.05, 0.05, 0.06, 0.06), last_air_time=(0.12, 0.10, 0.10, 0.10))
    expected = math.exp(-((0.02 - 0.03) ** 2) / 0.01) * math.exp(-(0.015**2) / 0.01)
    assert g(ft) == pytest.approx(expected, rel=1e-5)


def test_gait_one_down_one_up():
    # FL landed 0.02 s ago, FR lands in 0.09-0.08 = 0.01 s: offset 0.03; rear likewise 0.005 + 0.01
    ft = feet(
        [1, 0, 1, 0],
        contact_time=(0.02, 0, 0.005, 0),
        air_time=(0, 0.08, 0, 0.08),
        last_air_time=(0, 0.09, 0, 0.09),
    )
    assert g(ft) == pytest.approx(1.0, abs=1e-6)


def test_gait_bound_scores_below_gallop():
    bound = g(feet([1, 1, 1, 1], contact_time=(0.1, 0.1, 0.05, 0.05)))  # pairs land together
    gallop = g(feet([1, 1, 1, 1], contact_time=(0.13, 0.10, 0.065, 0.05)))
    assert bound == pytest.approx(math.exp(-0.09 - 0.0225), rel=1e-5)  # 0.8936
    assert gallop == pytest.approx(1.0)


def test_gait_clip_activity_and_uprightness():
    far = g(feet([1, 1, 1, 1], contact_time=(2.0, 0.0, 0.05, 0.035)))  # offset clipped to 0.5 s
    assert far == pytest.approx(math.exp(-((0.5 - 0.03) ** 2) / 0.01), rel=1e-4)
    ft = feet([1, 1, 1, 1], contact_time=(0.10, 0.07, 0.05, 0.035))
    assert g(ft, command=torch.zeros(1, 3)) == 0.0  # not commanded, not moving
    assert g(ft, command=torch.zeros(1, 3), lin_vel_b=torch.tensor([[1.0, 0, 0]])) == pytest.approx(1.0)
    assert g(ft, gravity_b=torch.tensor([[0.0, -0.94, -0.35]])) == pytest.approx(0.5)  # 0.35 / 0.7


def undulation(theta: float, theta_dot: float, thigh_rear: float, thigh_front: float) -> float:
    q, qd = torch.zeros(1, 15), torch.zeros(1, 15)
    q[0, NAMES.index("pitch_spine")] = theta
    qd[0, NAMES.index("pitch_spine")] = theta_dot
    for n in ("RL_thigh", "RR_thigh"):
        qd[0, NAMES.index(n)] = thigh_rear
    for n in ("FL_thigh", "FR_thigh"):
        qd[0, NAMES.index(n)] = thigh_front
    return float(R.spine_undulation(state(joint_pos=q, joint_vel=qd))[0])


def test_undulation_phase():
    # legs spreading (rear back +0.2, front forward -0.2): v_leg = 0.2; spine extending at 0.5 rad/s
    assert undulation(0.0, 0.5, 0.2, -0.2) == pytest.approx(2 * math.tanh(0.5 * 0.2 * 10))
    assert undulation(0.0, -0.5, 0.2, -0.2) == pytest.approx(-2 * math.tanh(1.0))  # out of phase


def test_undulation_amplitude_clamp_is_asymmetric_and_excess_penalised():
    phase = 2 * math.tanh(0.5 * 0.2 * 10)
    # extension wanted (v_leg > 0), extended 0.1 < 0.2: bonus 1 + 1.5 * 0.1
    assert undulation(0.1, 0.5, 0.2, -0.2) == pytest.approx(phase * 1.15, rel=1e-5)
    # extended 0.3 > theta_ext 0.2: bonus clamped at 0.2, excess 0.1 penalised 2 * 0.1^2
    assert undulation(0.3, 0.5, 0.2, -0.2) == pytest.approx(phase * 1.3 - 0.02, rel=1e-5)
    # flexion wanted (legs gathering, v_leg = -0.2), flexed 0.3 < theta_flex 0.7: no clamp
    assert undulation(-0.3, -0.5, -0.2, 0.2) == pytest.approx(phase * 1.45, rel=1e-5)
    # flexed 0.9 > 0.7: clamped at 0.7, excess 0.2 penalised 2 * 0.04
    assert undulation(-0.9, -0.5, -0.2, 0.2) == pytest.approx(phase * (1 + 1.5 * 0.7) - 0.08, rel=1e-5)
    # against the phase (extended while flexion is wanted): no bonus below zero
    assert undulation(0.3, -0.5, -0.2, 0.2) == pytest.approx(phase, rel=1e-5)


def test_pitch_extension_is_penalised_in_any_phase_and_flexion_never():
    q = torch.zeros(3, 15)
    q[:, NAMES.index("pitch_spine")] = torch.tensor([0.27, 0.10, -0.50])
    qd = torch.zeros(3, 15)
    qd[0, NAMES.index("RL_thigh")] = qd[0, NAMES.index("RR_thigh")] = -0.2  # flexion phase, v_leg < 0
    out = R.spine_pitch_extension(state(3, joint_pos=q, joint_vel=qd))
    # 0.27 - 0.15 = 0.12 although eq. (6) is silent there (its penalty needs s > 0)
    assert out.tolist() == pytest.approx([0.12, 0.0, 0.0], abs=1e-6)
    assert undulation(0.27, -0.5, -0.2, 0.2) == pytest.approx(2 * math.tanh(1.0), rel=1e-5)


def steering(theta: float, omega: float) -> float:
    q = torch.zeros(1, 15)
    q[0, NAMES.index("yaw_spine")] = theta
    return float(R.spine_steering(state(joint_pos=q, command=torch.tensor([[1.0, 0, omega]])))[0])


def test_steering_dead_zone_and_sign():
    assert steering(-0.3, 0.29) == 0.0 and steering(0.3, -0.1) == 0.0
    assert steering(-0.3, 2.0) == pytest.approx(math.tanh(0.3 / 2.0 * 3.5))  # 0.4817
    assert steering(0.3, 2.0) == pytest.approx(-math.tanh(0.525))
    assert steering(0.3, -2.0) == pytest.approx(math.tanh(0.525))


def test_steering_rewards_the_bend_that_turns_the_front_left():
    """A left-turn command (ω* > 0) rewards the yaw angle that physically turns the front trunk's
    heading to the left of the rear trunk's, in the model itself."""
    model = build.load_model("spine")
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    data.qpos[model.joint("yaw_spine").qposadr[0]] = -0.3
    mujoco.mj_kinematics(model, data)
    front = data.xmat[model.body("trunk_front").id].reshape(3, 3)
    rear = data.xmat[model.body("trunk_rear").id].reshape(3, 3)
    heading = rear.T @ front[:, 0]  # the front's forward axis seen from the rear trunk
    assert math.atan2(heading[1], heading[0]) == pytest.approx(0.3)  # turned left by 0.3
    assert steering(-0.3, 2.0) > 0


def test_feet_air_time_and_slide():
    ft = feet([1, 1, 0, 0], contact_time=(0.1, 0.1, 0, 0))
    ft.first_contact = torch.tensor([[True, False, False, False]])
    ft.last_air_time = torch.tensor([[0.26, 0.0, 0.0, 0.0]])
    assert float(R.feet_air_time(state(feet=ft))[0]) == pytest.approx(0.2)
    v = torch.zeros(1, 4, 3)
    v[0, 0, :2] = torch.tensor([0.3, 0.4])  # planted foot sliding at 0.5 m/s
    v[0, 2, :2] = torch.tensor([3.0, 0.0])  # swinging foot: not sliding
    assert float(R.feet_slide(state(feet=ft, foot_vel=v))[0]) == pytest.approx(0.5)


def test_turn_task_leaves_the_yaw_spine_free_to_steer():
    """A 0.5 rad yaw-spine bend costs 0.5 in the gallop task's deviation penalty, nothing in the
    turn task's; a 0.3 rad roll-spine bend costs 0.3 in both."""
    from scheetah.tasks import make_task

    q = torch.zeros(1, len(NAMES))
    q[0, NAMES.index("yaw_spine")] = 0.5
    s_yaw = state(joint_pos=q)
    q = torch.zeros(1, len(NAMES))
    q[0, NAMES.index("roll_spine")] = -0.3
    s_roll = state(joint_pos=q)
    for task, yaw_cost in (("gallop", 0.5), ("turn", 0.0)):
        term = make_task(task, "spine").env.rewards["joint_deviation_l1"]
        assert term.func(s_yaw, **term.params).item() == pytest.approx(yaw_cost)
        assert term.func(s_roll, **term.params).item() == pytest.approx(0.3)


def test_turn_task_narrow_yaw_kernel_is_steeper_near_the_target():
    """The turn task's two yaw-rate kernels at a 2 rad/s command: 0.4 rad/s short costs
    1 - exp(-(0.4/1.6)²) = 6.1 % of the wide one (std 1.6, as the shipped runs set it) and
    1 - exp(-1) = 63 % of the narrow one (std 0.4), which is off until its weight is set."""
    from scheetah.tasks import make_task

    terms = make_task("turn", "rigid").env.rewards
    fine = terms["track_ang_vel_z_fine"]
    assert fine.weight == 0.0
    s = state(command=torch.tensor([[2.0, 0, 2.0]]), ang_vel_b=torch.tensor([[0.0, 0, 1.6]]))
    assert float(fine.func(s, **fine.params)[0]) == pytest.approx(math.exp(-1.0), rel=1e-5)
    assert float(R.track_ang_vel_z_exp(s, std=1.6)[0]) == pytest.approx(math.exp(-1 / 16), rel=1e-5)


def test_turn_task_narrow_forward_kernel_prices_a_slowdown():
    """The turn task's narrow forward-velocity kernel (std 0.3, off until its weight is set) at a
    2 m/s command run at 1.7 m/s: exp(-(0.3/0.3)²) = e^-1, 63 % lost, where the wide kernel
    (std 0.8) keeps exp(-(0.3/0.8)²) = 0.869."""
    from scheetah.tasks import make_task

    terms = make_task("turn", "rigid").env.rewards
    fine = terms["track_lin_vel_xy_fine"]
    assert fine.weight == 0.0
    s = state(command=torch.tensor([[2.0, 0, 2.0]]), lin_vel_b=torch.tensor([[1.7, 0, 0.0]]))
    assert float(fine.func(s, **fine.params)[0]) == pytest.approx(math.exp(-1.0), rel=1e-5)
    wide = terms["track_lin_vel_xy_exp"]
    assert float(wide.func(s, **wide.params)[0]) == pytest.approx(math.exp(-((0.3 / 0.8) ** 2)), rel=1e-5)


def test_turn_task_crouch_term_rewards_a_lower_base():
    """The turn task's crouch term (off until its weight is set): the base at its standing 0.36 m
    earns exp(-(0.06 / 0.1)²) = 0.698 of it, at the 0.30 m target all of it."""
    from scheetah.tasks import make_task

    term = make_task("turn", "spine").env.rewards["base_height_exp"]
    assert term.weight == 0.0
    pos = torch.tensor([[0.0, 0.0, 0.36], [0.0, 0.0, 0.30]])
    r = term.func(state(2, base_pos=pos), **term.params)
    assert r.tolist() == pytest.approx([math.exp(-0.36), 1.0], rel=1e-5)


def test_yaw_error_l1_keeps_its_slope_where_the_kernel_is_flat():
    """An 8 rad/s command turned at 3.5 rad/s (the shipped turn-spine at 1 m/s): the wide kernel
    (std 1.6) gives exp(-(4.5/1.6)²) = 0.00037 and turning 1 rad/s faster adds only 0.006 to it,
    while the L1 penalty drops by exactly 1 per rad/s gained, in either direction of the error."""
    from scheetah.tasks import make_task

    term = make_task("turn", "spine").env.rewards["ang_vel_z_error_l1"]
    assert term.weight == 0.0
    cmd = torch.tensor([[1.0, 0, 8.0]] * 3)
    s = state(command=cmd, ang_vel_b=torch.tensor([[0.0, 0, 3.5], [0.0, 0, 4.5], [0.0, 0, 9.0]]))
    assert term.func(s).tolist() == pytest.approx([4.5, 3.5, 1.0])
    wide = R.track_ang_vel_z_exp(s, std=1.6)
    assert float(wide[0]) == pytest.approx(math.exp(-((4.5 / 1.6) ** 2)), rel=1e-5)
    assert float(wide[1] - wide[0]) < 0.01


def test_forward_error_l1_keeps_its_slope_where_the_gallop_kernel_is_flat():
    """An 8 m/s command run at 6.28 m/s (the session-16 gallop-spine): the gallop kernel (std 0.8)
    gives exp(-(1.72/0.8)²) = 0.0098 and its slope there is 2 · 1.72 / 0.8² · 0.0098 = 0.053 per
    m/s, while the L1 penalty drops by exactly 1 per m/s gained; sideways velocity and yaw rate do
    not enter it."""
    from scheetah.tasks import make_task

    term = make_task("gallop", "spine").env.rewards["lin_vel_x_error_l1"]
    assert term.weight == 0.0
    assert "lin_vel_x_error_l1" in make_task("gallop", "rigid").env.rewards  # both robots have it
    cmd = torch.tensor([[8.0, 0, 0.0]] * 3)
    vel = torch.tensor([[6.28, 0, 0], [6.78, 0.5, 0], [9.0, 0, 0]], dtype=torch.float64)
    s = state(command=cmd, lin_vel_b=vel, ang_vel_b=torch.tensor([[0.0, 0, 2.0]] * 3))
    assert term.func(s).tolist() == pytest.approx([1.72, 1.22, 1.0])
    near = torch.tensor([[6.28, 0, 0], [6.275, 0, 0], [6.285, 0, 0]], dtype=torch.float64)
    kernel = R.track_lin_vel_xy_exp(state(command=cmd.double(), lin_vel_b=near), std=0.8)
    assert float(kernel[0]) == pytest.approx(math.exp(-((1.72 / 0.8) ** 2)), rel=1e-5)
    assert float(kernel[2] - kernel[1]) / 0.01 == pytest.approx(2 * 1.72 / 0.64 * 0.0098, rel=0.01)


def test_turn_task_bank_term_rewards_leaning_into_the_turn():
    """The turn task's bank term (off until its weight is set): a left turn at 1 m/s and
    g·tan(0.2) = 1.989 rad/s is a coordinated turn banked 0.2 rad; the base rolled 0.2 rad to the
    left (its left side down, quaternion about x by -0.2) earns all of it, rolled as far to the
    right exp(-(2 sin 0.2 / 0.25)²) = 8 % of it, and level exp(-(sin 0.2 / 0.25)²) = 53 %."""
    from scheetah.envs.locomotion import quat_rotate_inverse
    from scheetah.tasks import make_task

    term = make_task("turn", "spine").env.rewards["bank_into_turn"]
    assert term.weight == 0.0
    rolls = torch.tensor([-0.2, 0.2, 0.0])
    quat = torch.stack([torch.cos(rolls / 2), torch.sin(rolls / 2), 0 * rolls, 0 * rolls], dim=1)
    gravity_b = quat_rotate_inverse(quat, torch.tensor([[0.0, 0.0, -1.0]]).repeat(3, 1))
    left_side = np.zeros(3)
    mujoco.mju_rotVecQuat(left_side, np.array([0.0, 1.0, 0.0]), quat[0].double().numpy())
    assert left_side[2] == pytest.approx(-math.sin(0.2))  # MuJoCo's convention: its left side down
    wz = 9.81 * math.tan(0.2)
    s = state(
        3,
        gravity_b=gravity_b,
        lin_vel_b=torch.tensor([[1.0, 0, 0]]).repeat(3, 1),
        ang_vel_b=torch.tensor([[0, 0, wz]]).repeat(3, 1),
    )
    r = term.func(s, **term.params)
    s2 = math.sin(0.2)
    assert r.tolist() == pytest.approx(
        [1.0, math.exp(-((2 * s2 / 0.25) ** 2)), math.exp(-((s2 / 0.25) ** 2))], rel=1e-4
    )


def test_turn_task_yaw_bend_term_asks_for_a_bend_only_past_the_unbent_limit():
    """The spine turn task's yaw-bend term (off until its weight is set; the rigid task has none):
    at (1 m/s, 6 rad/s), a 6 m/s² demand, the target is the full -0.8 rad for a left turn, which
    earns all of it; at (1, 5.25) the target is half, -0.4, so the unbent spine earns
    exp(-(0.4/0.5)²) = 53 %; a right turn (1, -6) wants +0.8; in place (0, 8) and at (2, 2), 4 m/s²,
    it is silent whatever the spine does."""
    from scheetah.tasks import make_task

    assert "spine_yaw_bend" not in make_task("turn", "rigid").env.rewards
    term = make_task("turn", "spine").env.rewards["spine_yaw_bend"]
    assert term.weight == 0.0
    commands = torch.tensor([[1.0, 0, 6.0], [1.0, 0, 5.25], [1.0, 0, -6.0], [0.0, 0, 8.0], [2.0, 0, 2.0]])
    pos = torch.zeros(5, len(NAMES))
    yaw = NAMES.index("yaw_spine")
    pos[:, yaw] = torch.tensor([-0.8, 0.0, 0.8, -0.8, 0.0])
    r = term.func(state(5, command=commands, joint_pos=pos), **term.params)
    assert r.tolist() == pytest.approx([1.0, math.exp(-((0.4 / 0.5) ** 2)), 1.0, 0.0, 0.0], rel=1e-5)
