"""The environment's configuration: every field a user can set, with its docstring."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from scheetah import checks as C
from scheetah.mdp import rewards as R
from scheetah.mdp.commands import CommandConfig
from scheetah.robot import build, spec
from scheetah.sim.base import BACKEND_RULES

PHYSICS_DT_MAX = 0.02
"""The longest physics step accepted, s (four times the model's 0.005)."""
ARMATURE_MAX = 1.0
"""The largest armature accepted, kg·m² (a hundred times the spec's 0.01)."""


@dataclass(frozen=True)
class DomainRandConfig(C.Checked):
    """Per-robot randomisation, each part switchable; ranges from robot_lab's defaults."""

    RULES = {
        "friction_range": C.span(C.positive),
        "base_mass_range": C.span(),
        "link_mass_scale": C.span(C.positive),
        "com_range": C.non_negative,
        "gain_scale": C.span(C.positive),
        "push_interval_s": C.span(C.positive),
        "push_velocity": C.non_negative,
        "latency_steps": C.span(C.between(0, 10)),
        "bump_height": C.span(C.between(0, 0.1)),
        "bump_count": C.between(1, 400),
    }

    friction: bool = True
    """Randomise the foot-floor friction coefficient at every reset."""
    friction_range: tuple[float, float] = (0.3, 1.0)
    """Range of the sliding friction coefficient."""
    friction_curriculum: bool = False
    """Grow the slippery floors with the forward command's curriculum: the range's low end is
    drawn from ``hi - (hi - lo) * f``, f the forward range's fraction, so the slipperiest floors
    come last. A gallop of the spine robot at a 3.2 m/s curriculum fell in 5 of 8 trials on
    friction 0.2, none under 40 ms of latency, on 4 cm bumps or on a command step
    (``scheetah eval robust``, docs/training.md)."""
    base_mass: bool = True
    """Add a payload to the base (front trunk) at every reset."""
    base_mass_range: tuple[float, float] = (-1.0, 3.0)
    """Added base mass, kg."""
    link_mass: bool = True
    """Scale every other link's mass (and inertia) at every reset."""
    link_mass_scale: tuple[float, float] = (0.7, 1.3)
    """Range of the link mass scale."""
    com: bool = True
    """Shift the base's centre of mass at every reset."""
    com_range: float = 0.05
    """Half-width of the centre-of-mass shift on each axis, m."""
    gains: bool = True
    """Scale each actuator's Kp and Kd at every reset."""
    gain_scale: tuple[float, float] = (0.5, 2.0)
    """Range of the gain scale."""
    push: bool = True
    """Push robots by changing their base velocity now and then."""
    push_interval_s: tuple[float, float] = (10.0, 15.0)
    """Seconds between pushes of a robot."""
    push_velocity: float = 0.5
    """Half-width of the horizontal velocity change of a push, m/s."""
    latency: bool = False
    """Deliver each robot's actions to its motors ``latency_steps`` control steps late (a delay
    drawn at every reset, per robot; ``envs.latency``). Off: every action acts at once, as in the
    paper. The policy still observes its own last action, not the delayed one."""
    latency_steps: tuple[int, int] = (0, 2)
    """Range of the per-robot action delay, control steps (at 50 Hz, 0-2 is 0-40 ms)."""
    bumps: bool = False
    """Uneven ground: ``bump_count`` box bumps 0.2 m square around each robot, each of a height
    drawn from ``bump_height`` at every reset, travelling with the robot (``sim.terrain``). Off: a
    flat floor, as in the paper."""
    bump_height: tuple[float, float] = (0.0, 0.04)
    """Range of a bump's height above the floor, m."""
    bump_count: int = 25
    """Bumps per robot, on a jittered grid 0.5 m apart (25: a 2.5 m square patch)."""
    conditions_curriculum: bool = False
    """Grow the conditions with the forward command's curriculum: bump heights, the latency's range
    above its low end and the share of jumping commands are scaled by the forward range's fraction,
    so a robot meets them in full only once it runs the full command range. Off: in full from the
    first iteration."""

    @classmethod
    def off(cls) -> DomainRandConfig:
        return cls(friction=False, base_mass=False, link_mass=False, com=False, gains=False, push=False)


def default_rewards() -> dict[str, R.RewardTerm]:
    """A plain velocity-tracking reward set (robot_lab's base terms); the paper's tasks add theirs."""
    return {
        "track_lin_vel_xy_exp": R.RewardTerm(R.track_lin_vel_xy_exp, 3.0, {"std": 0.5}),
        "track_ang_vel_z_exp": R.RewardTerm(R.track_ang_vel_z_exp, 1.5, {"std": 0.5}),
        "lin_vel_z_l2": R.RewardTerm(R.lin_vel_z_l2, -2.0),
        "ang_vel_xy_l2": R.RewardTerm(R.ang_vel_xy_l2, -0.05),
        "flat_orientation_l2": R.RewardTerm(R.flat_orientation_l2, -2.0),
        "action_rate_l2": R.RewardTerm(R.action_rate_l2, -0.01),
        "joint_torques_l2": R.RewardTerm(R.joint_torques_l2, -2.5e-5),
        "undesired_contacts": R.RewardTerm(R.undesired_contacts, -1.0),
        "feet_air_time": R.RewardTerm(R.feet_air_time, 0.5, {"threshold": 0.06}),
    }


def _orientation(text: str) -> bool:
    """``random`` or ``ROLL,PITCH`` in degrees."""
    if text == "random":
        return True
    try:
        return len(angles := [float(x) for x in text.split(",")]) == 2 and all(map(math.isfinite, angles))
    except ValueError:
        return False


def fall_roll_pitch(text: str) -> tuple[float, float] | None:
    """A checked ``fall_orientation`` as (roll, pitch) in radians, or None for ``random``."""
    if text == "random":
        return None
    roll, pitch = (math.radians(float(x)) for x in text.split(","))
    return roll, pitch


@dataclass(frozen=True)
class EnvConfig(C.Checked):
    """The batched locomotion environment."""

    RULES = {
        "robot": C.one_of(*spec.VARIANTS),
        "num_envs": C.at_least(1),
        "threads": C.non_negative,
        **BACKEND_RULES,
        "seed": C.non_negative,
        "episode_length_s": C.positive,
        "decimation": C.at_least(1),
        "physics_dt": C.between(0, PHYSICS_DT_MAX, open_low=True),
        "armature": C.between(0, ARMATURE_MAX),
        "action_clip": C.positive,
        "reset_mode": C.one_of("stand", "fall"),
        "joint_noise": C.non_negative,
        "fall_height": C.positive,
        "fall_orientation": C.that(_orientation, "must be random or ROLL,PITCH in degrees"),
        "fall_orientation_noise_deg": C.non_negative,
        "contact_debounce_steps": C.non_negative,
        "contact_grace_s": C.non_negative,
        "spine_assist_stiffness": C.non_negative,
        "spine_assist_iterations": C.non_negative,
        "spine_assist_hold": C.non_negative,
        "hip_action_scale": C.positive,
        "rewards": C.reward_terms,
    }

    robot: str = "spine"
    """Robot variant: spine (15 actions) or rigid (12 actions)."""
    num_envs: int = 4096
    """Robots simulated together."""
    threads: int = 0
    """Physics threads; 0 uses every core (the mujoco backend's)."""
    backend: str = "mujoco"
    """Physics engine: ``mujoco`` (C MuJoCo on the CPU's cores) or ``warp`` (MuJoCo Warp, ``pip
    install 'scheetah[gpu]'``; the same env, MDP and training above it)."""
    device: str = "cpu"
    """Where the warp backend simulates: ``cuda``, ``cuda:N``, or ``cpu`` (Warp's CPU device, 8-20x
    slower than C MuJoCo: for tests). The mujoco backend runs on the CPU only."""
    seed: int = 0
    """Seed of every random draw of the environment."""
    episode_length_s: float = 20.0
    """Episode length; reaching it is a time-out, not a failure."""
    decimation: int = build.SUBSTEPS
    """Physics steps per control step (0.0025 s x 8 = 50 Hz)."""
    physics_dt: float = build.TIMESTEP
    """Physics time step, s (the robot model's 0.0025 by default). Changed with ``decimation`` to
    keep the 50 Hz policy (0.005 s x 4: half the physics, which the spec's armature does not
    keep stable on slippery floors; 0.01 kg·m² does)."""
    armature: float | None = None
    """Reflected rotor inertia of every actuated joint, kg·m²; None keeps the robot spec's
    (``spec.Motor.armature``, 0.002). The reference release has none (0). With 0 the light calves
    chatter at 0.005 s steps (the motor's back-EMF acts as damping, which an explicit step
    over-corrects once the inertia is that of the bare calf); at 0.0025 they do not. Exported in
    policy.json with ``physics_dt`` and ``decimation``; every evaluation runs the policy on them."""
    action_clip: float = 100.0
    """Actions are clipped to ±this before scaling (robot_lab)."""
    observation_noise: bool = True
    """Add the layout's noise to the policy observations."""
    reset_mode: str = "stand"
    """``stand``: at home with joint noise; ``fall``: free fall from ``fall_height``."""
    random_heading: bool = True
    """Reset robots facing a random direction (else along ``heading``, as the experiments need)."""
    heading: float = 0.0
    """Yaw of a reset when ``random_heading`` is off, rad."""
    joint_noise: float = 0.1
    """Half-width of the uniform noise on the joint angles at reset, rad."""
    fall_height: float = 2.0
    """Base height of a ``fall`` reset, m."""
    fall_orientation: str = "random"
    """``random`` (uniform over all rotations, up to full inversions) or ``ROLL,PITCH`` in degrees."""
    fall_orientation_noise_deg: float = 0.0
    """Uniform noise on a given fall orientation's roll and pitch, degrees."""
    contact_debounce_steps: int = 2
    """Foot-contact gaps of up to this many physics steps inside a stance are bridged (the soft
    contact bounces); 0 takes every reading as it comes."""
    contact_grace_s: float = 0.1
    """Trunk/spine/thigh floor contacts end an episode only after this long since the reset."""
    spine_assist_stiffness: float = 0.0
    """Training aid, off at 0: a spring on each spine joint (N·m/rad, towards straight, with a
    damper of 2 % of it in N·m·s/rad) that starts nearly rigid and fades out geometrically to 1 %
    over ``spine_assist_iterations`` training iterations, then is gone. A spine run started from
    the rigid twin (``--init-from-rigid``) meets the spine's compliance gradually instead of all at
    once: the spine motor's 150 N·m/rad and 50 N·m cannot hold the trunk straight under a gallop's
    loads (the rigid gallop transplanted runs 4.33 m/s on the spine robot, 5.21 with the spine
    stiffened by 3000 N·m/rad). Evaluations never have it."""
    spine_assist_iterations: int = 0
    """Training iterations over which ``spine_assist_stiffness`` fades out."""
    spine_assist_hold: int = 0
    """Training iterations the spring stays at ``spine_assist_stiffness`` before it starts to fade:
    a spine robot trained from scratch first learns its gait on a trunk as stiff as the rigid
    twin's, then meets its spine's compliance (the rigid twin has no spine: nothing to act on)."""
    hip_action_scale: float = spec.ACTION_SCALE["hip"]
    """Hip (abduction) target per unit action, rad (the release's 0.125; thigh, calf and spine keep
    ``spec.ACTION_SCALE``). Exported in policy.json, which every evaluation reads it from. Turn
    policies trained at 0.125 and run at 0.25 with no retraining turned 6.49 (spine) rad/s in place
    against 5.52–5.79 at 0.125 (docs/training.md, turn settings)."""
    commands: CommandConfig = field(default_factory=CommandConfig)
    randomization: DomainRandConfig = field(default_factory=DomainRandConfig)
    rewards: dict = field(default_factory=default_rewards)


def physics_problem(physics_dt: float, armature: float | None) -> str | None:
    """What is wrong with a physics step and armature, if anything (one line)."""
    if not 0 < physics_dt <= PHYSICS_DT_MAX:
        return f"physics_dt {physics_dt} must be in (0, {PHYSICS_DT_MAX}] s"
    if armature is not None and not 0 <= armature <= ARMATURE_MAX:
        return f"armature {armature} must be in [0, {ARMATURE_MAX:g}] kg m^2"
    return None
