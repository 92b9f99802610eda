"""The paper's tasks as configs: which reward terms with which weights, commands, resets.

Each task exists for ``--robot spine`` and ``--robot rigid``, identical except the spine-only
terms (undulation, steering, pitch extension), which the rigid twin has no joint for.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, replace

from scheetah import checks as C
from scheetah.envs.config import DomainRandConfig, EnvConfig
from scheetah.mdp import rewards as R
from scheetah.mdp.commands import CommandConfig
from scheetah.robot import spec
from scheetah.train.ppo import PPOConfig

SPINE_ONLY: tuple[str, ...] = (
    "spine_undulation",
    "spine_steering",
    "spine_pitch_extension",
    "spine_yaw_bend",
)


@dataclass(frozen=True)
class TaskConfig(C.Checked):
    """Everything ``scheetah train`` runs: the environment, PPO, and how long."""

    RULES = {"iterations": C.at_least(1), "init_spine_std": C.positive}

    task: str = "gallop"
    """Task name."""
    iterations: int = 1500
    """PPO iterations (each num_envs x num_steps_per_env samples)."""
    env: EnvConfig = field(default_factory=EnvConfig)
    ppo: PPOConfig = field(default_factory=PPOConfig)
    init_from: str = ""
    """Checkpoint of the same robot whose networks (and observation normaliser) start this run: a
    warm start from an easier task. Empty: random initial networks. Curriculum and iteration count
    start fresh, the optimizer too unless ``init_optimizer``."""
    init_optimizer: bool = False
    """With ``init_from`` (same robot, same networks): also take its optimizer's state, Adam's
    moments and the adaptive learning rate, so that a fine-tune of the same task goes on from where
    that run was instead of from a fresh Adam at ``ppo.learning_rate`` (1e-3, about 100 times the
    rate the adaptive schedule holds late in a gallop run). Set with ``--set init_optimizer=true``.
    Three ``--init-from`` runs from one 6.08 m/s gallop fell to about 4.5 m/s within 25
    iterations while ``--resume`` of the same checkpoint kept 5.98."""
    init_curriculum: bool = False
    """With ``init_from`` (same robot): also start the command curriculum where that run's
    checkpoint had it (its forward and yaw ranges' fractions), so that a stage that changes the
    conditions of an earlier stage's task (a gallop taken onto slippery floors, bumps and latency)
    starts at the ranges its policy already runs instead of climbing again from
    ``curriculum_start``. Set with ``--set init_curriculum=true``."""
    init_from_rigid: bool = False
    """``init_from`` is a rigid-trunk checkpoint starting a spine run (``train.transplant``): the
    rigid networks' weights for every input and output the two robots share, zero weight on the
    spine joints' inputs and zero spine outputs (the spine held straight by its PD loop)."""
    init_spine_std: float = 0.3
    """With ``init_from_rigid``: the spine actions' starting exploration noise std."""
    random_episode_start: bool = True
    """Start each robot's first episode at a random point of its length (rsl-rl's
    ``init_at_random_ep_len``, which Isaac Lab's training script sets), so that episodes end spread
    over the iterations instead of all together, and the curriculum, which scores only episodes
    begun under the current range, is scored every iteration instead of once per episode length.
    The cut first episodes are not scored."""


def run_rewards() -> dict[str, R.RewardTerm]:
    """The release's run task (training.md): its weights, the paper's gait and undulation terms."""
    T = R.RewardTerm
    return {
        "track_lin_vel_xy_exp": T(R.track_lin_vel_xy_exp, 5.0, {"std": 0.8}),
        "track_ang_vel_z_exp": T(R.track_ang_vel_z_exp, 1.5, {"std": 0.8}),
        "gallop_gait": T(R.gallop_gait, 1.2),
        "spine_undulation": T(R.spine_undulation, 0.8),
        "spine_pitch_extension": T(R.spine_pitch_extension, 0.0),
        "feet_air_time": T(R.feet_air_time, 1.2, {"threshold": 0.06}),
        "upright": T(R.upright, 2.0),
        "feet_contact_without_cmd": T(R.feet_contact_without_cmd, 0.1),
        "stand_still": T(R.stand_still, -2.0),
        "joint_deviation_l1": T(R.joint_deviation_l1, -2.0, {"joints": ("hip", "yaw_spine", "roll_spine")}),
        "joint_pos_limits": T(R.joint_pos_limits, -1.0),
        "undesired_contacts": T(R.undesired_contacts, -1.0),
        "feet_air_time_variance": T(R.feet_air_time_variance, -0.8),
        "feet_slide": T(R.feet_slide, -0.3),
        "action_rate_l2": T(R.action_rate_l2, -0.003),
        "joint_power": T(R.joint_power, -1.4e-5),
        "contact_forces": T(R.contact_forces, -1.5e-4),
        "joint_acc_l2": T(R.joint_acc_l2, -1e-8),
        "joint_torques_l2": T(R.joint_torques_l2, -1e-9),
    }


def gallop(robot: str) -> TaskConfig:
    """Straight-line velocity tracking up to 8 m/s with the gallop gait and spine undulation rewards."""
    commands = CommandConfig(
        lin_vel_x=(0.0, 8.0), lin_vel_y=(0.0, 0.0), ang_vel_z=(-0.5, 0.5), curriculum=True, ramp=True
    )
    rewards = run_rewards()
    # A linear forward-velocity error penalty (off unless its weight is set): see R.lin_vel_x_error_l1.
    rewards["lin_vel_x_error_l1"] = R.RewardTerm(R.lin_vel_x_error_l1, 0.0)
    env = EnvConfig(robot=robot, commands=commands, rewards=rewards)
    return TaskConfig(task="gallop", env=env)


def turn(robot: str) -> TaskConfig:
    """Yaw-rate tracking up to ±8 rad/s, in place and while moving, the yaw command delayed behind
    the linear one, with the spine steering reward."""
    commands = CommandConfig(
        lin_vel_x=(0.0, 2.0),
        lin_vel_y=(0.0, 0.0),
        ang_vel_z=(-8.0, 8.0),
        curriculum=True,
        ramp=True,
        yaw_delay_s=(1.0, 3.0),
        small_lin=0.2,
    )
    rewards = run_rewards()
    rewards["spine_steering"] = R.RewardTerm(R.spine_steering, 0.8, {"omega_threshold": 0.3, "k": 3.5})
    # The yaw spine bent hard where a turn asks for more than an unbent spine gives (off unless its
    # weight is set): see R.spine_yaw_bend.
    rewards["spine_yaw_bend"] = R.RewardTerm(R.spine_yaw_bend, 0.0)
    # A second, narrow yaw-rate kernel (off unless its weight is set). The wide one (std 1.6 in the
    # shipped turn runs) keeps a gradient at an 8 rad/s command but is nearly flat near the target:
    # a 0.4 rad/s shortfall costs 6 % of it, and a spine turn policy trained on the wide kernel
    # alone turned 1.57 rad/s at 2 m/s for a 2 rad/s command while turning 1.77 when asked for 3.
    rewards["track_ang_vel_z_fine"] = R.RewardTerm(R.track_ang_vel_z_exp, 0.0, {"std": 0.4})
    # A narrow forward-velocity kernel (off unless its weight is set), the counterpart of the
    # narrow yaw one: the wide kernel (std 0.8) prices a 0.3 m/s shortfall at 13 % of its weight,
    # so at the limit of its grip the shipped turn-spine gives up forward speed for yaw rate (at 2 m/s
    # on the figure-8's arcs it slows down; at 1 m/s and 5 rad/s it runs 0.6-0.8 m/s).
    rewards["track_lin_vel_xy_fine"] = R.RewardTerm(R.track_lin_vel_xy_exp, 0.0, {"std": 0.3})
    # A crouch (off unless its weight is set): the moving turn is held by the load on the outer
    # feet, the floor pushing the centre of mass inward at about 4 m/s² under the static tipping
    # limit g·w/h of its stance (scheetah analyse turn); a lower base raises that limit.
    rewards["base_height_exp"] = R.RewardTerm(R.base_height_exp, 0.0, {"target": 0.30, "std": 0.1})
    # A bank (off unless its weight is set): the same load limit, raised by leaning the trunk into
    # the turn instead of lowering it; at (1, 5) the turn-spine of stage 8 (policies/turn-spine/
    # README.md) banks its front trunk 0-4°
    # where a coordinated turn banks 24°. A wide kernel (std 0.25 in sin φ, about 14°), so a level
    # trunk there still earns 7 % of it and a half-way bank 50 %.
    rewards["bank_into_turn"] = R.RewardTerm(R.bank_into_turn, 0.0, {"std": 0.25})
    # A linear yaw-rate error penalty (off unless its weight is set): measured on the shipped
    # turn-spine at 1 m/s, an 8 rad/s command is turned at 3.5 rad/s, where both kernels are flat.
    rewards["ang_vel_z_error_l1"] = R.RewardTerm(R.ang_vel_z_error_l1, 0.0)
    # The run task's deviation penalty on the yaw spine (-2 per rad) outweighs the steering reward
    # that asks for yaw (+0.8, tanh-bounded): measured on the first spine turn run, -0.65/s against
    # +0.15/s, and its yaw curriculum never left 10 %. The rigid twin has no yaw spine, so this
    # change leaves its task as it was.
    rewards["joint_deviation_l1"] = replace(
        rewards["joint_deviation_l1"], params={"joints": ("hip", "roll_spine")}
    )
    env = EnvConfig(robot=robot, commands=commands, rewards=rewards)
    return TaskConfig(task="turn", env=env)


def righting(robot: str) -> TaskConfig:
    """Free fall from 2 m in a random orientation (up to a full inversion), ending standing on four
    feet. Episodes of 3 s (release). Success is the paper's: a four-foot landing with the trunk never
    touching the ground, so a trunk, spine-link or thigh contact ends the episode as a failure."""
    T = R.RewardTerm
    commands = CommandConfig(lin_vel_x=(0.0, 0.0), lin_vel_y=(0.0, 0.0), ang_vel_z=(0.0, 0.0), ramp=False)
    rewards = {
        "upright": T(R.upright, 3.0),
        "base_height_exp": T(R.base_height_exp, 2.0, {"target": 0.37}),
        "feet_on_floor": T(R.feet_on_floor, 0.5),
        "alive": T(R.alive, 1.0),
        "ang_vel_xy_l2": T(R.ang_vel_xy_l2, -0.005),
        "action_rate_l2": T(R.action_rate_l2, -0.005),
        "contact_forces": T(R.contact_forces, -1.5e-4),
        "joint_torques_l2": T(R.joint_torques_l2, -1e-5),
    }
    env = EnvConfig(
        robot=robot,
        commands=commands,
        rewards=rewards,
        reset_mode="fall",
        fall_height=2.0,
        fall_orientation="random",
        episode_length_s=3.0,
        contact_grace_s=0.0,
        randomization=DomainRandConfig(push=False),
    )
    return TaskConfig(task="righting", env=env, iterations=800)


TASKS: dict[str, Callable[[str], TaskConfig]] = {"gallop": gallop, "turn": turn, "righting": righting}


def make_task(task: str, robot: str) -> TaskConfig:
    """The task's config for a robot variant; spine-only terms dropped for the rigid twin."""
    if task not in TASKS:
        raise ValueError(f"unknown task {task!r}: choose one of {', '.join(TASKS)}")
    spec.check_variant(robot)
    cfg = TASKS[task](robot)
    if robot == "rigid":
        rewards = {k: v for k, v in cfg.env.rewards.items() if k not in SPINE_ONLY}
        cfg = replace(cfg, env=replace(cfg.env, rewards=rewards))
    return cfg
