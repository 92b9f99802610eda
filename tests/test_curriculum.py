"""The velocity curriculum: which segments are scored, when a range grows, what a cut episode counts."""

from __future__ import annotations

import pytest
import torch

from scheetah.envs.config import DomainRandConfig, EnvConfig
from scheetah.envs.locomotion import LocomotionEnv
from tests.helpers import tiny


def quiet(**kw) -> EnvConfig:
    """No randomisation, no observation noise, no joint noise: deterministic physics."""
    base = dict(
        num_envs=4, threads=1, randomization=DomainRandConfig.off(), observation_noise=False, joint_noise=0.0
    )
    base.update(kw)
    return EnvConfig(**base)


@pytest.mark.parametrize("fresh", [True, False])
def test_curriculum_scores_only_episodes_run_under_the_current_range(fresh):
    from scheetah.mdp import rewards as R
    from scheetah.mdp.commands import CommandConfig

    commands = CommandConfig(lin_vel_x=(0.0, 1.0), curriculum=True, curriculum_fresh_scores=fresh)
    always = {  # std 100: the tracking reward is 1 whatever the robot does, so every score is 1.0
        "track_lin_vel_xy_exp": R.RewardTerm(R.track_lin_vel_xy_exp, 1.0, {"std": 100.0}),
        "track_ang_vel_z_exp": R.RewardTerm(R.track_ang_vel_z_exp, 1.0, {"std": 100.0}),
    }
    env = LocomotionEnv(quiet(episode_length_s=0.1, commands=commands, rewards=always))  # 5 steps
    env.episode_length_buf[2:] = -3  # robots 2 and 3 end 3 steps later, still under the first range

    logged = {}

    def run(steps: int) -> float:
        for _ in range(steps):
            env.step(torch.zeros(4, 15))
        logged.clear()
        logged.update(env.end_iteration())
        return logged["Curriculum/lin_fraction"]

    assert run(5) == pytest.approx(0.2)  # robots 0, 1 ended full episodes at 10 %: grow
    assert logged["Curriculum/lin_score"] == pytest.approx(1.0, abs=1e-5)  # 5 steps of reward 1 over 5
    # robots 2, 3 end now, but their episodes began under the 10 % range
    assert run(3) == pytest.approx(0.2 if fresh else 0.3)
    assert ("Curriculum/lin_score" in logged) is not fresh  # fresh: nothing scored, nothing logged
    # robots 0, 1 restarted before the range grew (targets drawn at 10 %): not scored; robots 2, 3
    # restarted after it, under 20 %: scored
    assert run(5) == pytest.approx(0.3 if fresh else 0.4)


def test_an_env_told_its_iteration_length_ends_each_iteration_itself():
    """``iteration_steps=4``: the curriculum is scored at the 4th, 8th, ... step and nowhere else,
    its state reaches rsl-rl's logger in that step's ``extras["log"]``, and the spine assist follows
    the iterations; an env not told (an evaluation's) never grows its ranges."""
    from scheetah.mdp import rewards as R
    from scheetah.mdp.commands import CommandConfig

    commands = CommandConfig(lin_vel_x=(0.0, 1.0), curriculum=True, curriculum_fresh_scores=False)
    always = {"track_lin_vel_xy_exp": R.RewardTerm(R.track_lin_vel_xy_exp, 1.0, {"std": 100.0})}
    kw = dict(episode_length_s=0.06, commands=commands, rewards=always, spine_assist_stiffness=100.0,
              spine_assist_iterations=2)  # fmt: skip
    env = LocomotionEnv(quiet(**kw), iteration_steps=4)  # episodes of 3 steps: scored in every iteration
    seen = []
    for step in range(1, 13):
        log = env.step(torch.zeros(4, 15))[3]["log"]
        seen.append((step, log.get("Curriculum/lin_fraction"), log.get("Train/spine_assist_stiffness")))
    assert [s for s in seen if s[1] is not None] == [(4, 0.2, 10.0), (8, pytest.approx(0.3), 0.0),
                                                     (12, pytest.approx(0.4), 0.0)]  # fmt: skip
    assert env.iteration == 3 and env.curriculum.lin_fraction == pytest.approx(0.4)
    still = LocomotionEnv(quiet(**kw))
    for _ in range(12):
        assert "Curriculum/lin_fraction" not in still.step(torch.zeros(4, 15))[3]["log"]
    assert still.curriculum.lin_fraction == pytest.approx(0.1) and still.spine_assist == 100.0


def test_segment_scores_wait_one_command_segment_not_one_episode():
    """Under ``segment`` a growth step is scored once targets drawn after it have run their
    resample_s; under ``episode`` only once episodes begun after it end. Robots reset together, so
    the targets drawn in the step of a growth (just before it) are stale and one more segment or
    episode passes: growths every 2 segments (10 steps) against every 2 episodes (20 steps). Every
    target lasts its 5 steps, the ones drawn at a reset inside a step too (they once lost one)."""
    from scheetah.mdp import rewards as R
    from scheetah.mdp.commands import CommandConfig

    always = {  # std 100: the tracking reward is 1 whatever the robot does, so every score is 1.0
        "track_lin_vel_xy_exp": R.RewardTerm(R.track_lin_vel_xy_exp, 1.0, {"std": 100.0}),
    }

    def growths(score: str) -> list[int]:
        commands = CommandConfig(
            lin_vel_x=(0.0, 1.0), curriculum=True, resample_s=0.1, curriculum_score=score
        )
        env = LocomotionEnv(quiet(episode_length_s=0.2, commands=commands, rewards=always))  # 10 steps
        out, fraction = [], 0.1
        for step in range(1, 31):  # one env step per "iteration"
            env.step(torch.zeros(4, 15))
            now = env.end_iteration()["Curriculum/lin_fraction"]
            if now > fraction + 1e-6:
                out.append(step)
            fraction = now
        return out

    assert growths("segment") == [5, 15, 25]
    assert growths("episode") == [10, 30]


def test_a_segment_cut_by_the_episode_end_is_scored_over_what_was_left():
    from scheetah.mdp import rewards as R
    from scheetah.mdp.commands import CommandConfig

    always = {"track_lin_vel_xy_exp": R.RewardTerm(R.track_lin_vel_xy_exp, 1.0, {"std": 100.0})}
    commands = CommandConfig(
        lin_vel_x=(0.0, 1.0), curriculum=True, resample_s=0.1, curriculum_score="segment",
        curriculum_fresh_scores=False,  # the second segment began before the range grew
    )  # fmt: skip
    env = LocomotionEnv(quiet(episode_length_s=0.18, commands=commands, rewards=always))  # 9 steps: 5 + 4
    for _ in range(5):
        env.step(torch.zeros(4, 15))
    assert env.end_iteration()["Curriculum/lin_score"] == pytest.approx(1.0, abs=1e-4)
    for _ in range(4):
        env.step(torch.zeros(4, 15))
    # 4 steps of reward 1 over the 0.08 s the episode left it: full marks, not 0.8 of 0.1 s
    assert env.end_iteration()["Curriculum/lin_score"] == pytest.approx(1.0, abs=1e-4)


def test_an_unknown_curriculum_score_is_refused():
    from scheetah.mdp.commands import CommandConfig

    with pytest.raises(ValueError, match="curriculum_score"):
        LocomotionEnv(quiet(commands=CommandConfig(curriculum_score="stride")))


def test_random_episode_start_spreads_the_ends_and_leaves_the_cut_episodes_unscored():
    """rsl-rl's init_at_random_ep_len: episodes end spread over time. The cut first episodes are
    not scored (a robot that ran a few steps of standing tracks perfectly and would grow the range
    at once); the episodes begun after them are, as they end."""
    from scheetah.mdp import rewards as R
    from scheetah.mdp.commands import CommandConfig

    always = {"track_lin_vel_xy_exp": R.RewardTerm(R.track_lin_vel_xy_exp, 1.0, {"std": 100.0})}
    commands = CommandConfig(lin_vel_x=(0.0, 1.0), curriculum=True)
    env = LocomotionEnv(quiet(num_envs=64, episode_length_s=0.2, commands=commands, rewards=always))
    env.randomize_episode_lengths()  # 10-step episodes: each robot at step 0..9 of its first one
    lengths = env.episode_length_buf.clone()
    assert 0 <= int(lengths.min()) and int(lengths.max()) <= 9 and len(set(lengths.tolist())) >= 8
    ends, fractions = [], []
    for _ in range(12):
        before = env.episode_length_buf.clone()
        env.step(torch.zeros(64, 15))
        ends.append(int((before == 9).sum()))  # the robots whose last step this was
        fractions.append(round(env.end_iteration()["Curriculum/lin_fraction"], 3))
    assert ends[:10] == [int((lengths == 9 - k).sum()) for k in range(10)]  # spread, one group a step
    assert fractions[:10] == [0.1] * 10  # the cut episodes: not scored
    assert fractions[10] == 0.2  # the first whole episodes (begun at step 1) end at step 11: grow


def test_evaluators_alone_are_scored():
    """``curriculum_evaluators``: a quarter of 8 robots (the last 2) act on the mean and alone are
    scored: after every robot's segment ends, 2 segments count for each range."""
    from scheetah.mdp.commands import CommandConfig
    from scheetah.mdp.curriculum import CurriculumScorer

    cfg = CommandConfig(curriculum=True, curriculum_evaluators=0.25)
    scorer = CurriculumScorer(cfg, 8, episode_length_s=20.0, dt=0.02)
    assert scorer.evaluators.tolist() == [False] * 6 + [True] * 2
    ids, sums = (
        torch.arange(8),
        {"track_lin_vel_xy_exp": torch.zeros(8), "track_ang_vel_z_exp": torch.zeros(8)},
    )
    scorer.open(ids, torch.zeros(8), sums)
    scorer.close(ids, torch.full((8,), 10.0), sums, {"track_lin_vel_xy_exp": 1.0, "track_ang_vel_z_exp": 1.0})
    assert scorer.counts == {"lin": 2, "ang": 2}
    assert not CurriculumScorer(CommandConfig(), 8, 20.0, 0.02).evaluators.any()  # off by default


def test_evaluators_act_on_the_mean_and_store_its_log_prob():
    import math

    from scheetah.tasks import make_task
    from scheetah.train.run import Runner

    cfg = tiny(make_task("gallop", "rigid"), env__commands__curriculum_evaluators=0.25)
    env = LocomotionEnv(cfg.env)
    runner = Runner(env, cfg, log_dir=None)
    obs = env.get_observations()
    actions = runner.alg.act(obs)
    mean = runner.alg.actor(obs)  # rsl-rl's deterministic output: the mean
    torch.testing.assert_close(actions[6:], mean[6:])
    assert (actions[:6] - mean[:6]).abs().min(dim=1).values.gt(0).all()  # the others drew noise
    std = runner.alg.actor.output_std[6:]
    at_mean = -(std.log() + 0.5 * math.log(2 * math.pi)).sum(dim=1)  # a Gaussian's log-density at its mean
    torch.testing.assert_close(runner.alg.transition.actions_log_prob[6:], at_mean)
    runner.learn(2)  # trains on
    # the last update's advantages: none for the evaluators, normalised ones (mean 0, std 1 over the
    # whole batch before the evaluators' were zeroed) for the others
    adv = runner.alg.storage.advantages
    assert adv.shape[1] == 8 and (adv[:, 6:] == 0).all()
    assert adv[:, :6].abs().gt(0).all()


def test_evaluators_add_nothing_to_the_policy_gradient():
    """The surrogate loss over the evaluators' transitions alone has no gradient (their advantages
    are zero), while the others' does: the evaluators cannot pull the noise toward zero."""
    from scheetah.tasks import make_task
    from scheetah.train.run import Runner

    cfg = tiny(make_task("gallop", "rigid"), env__commands__curriculum_evaluators=0.25)
    runner = Runner(LocomotionEnv(cfg.env), cfg, log_dir=None)
    runner.learn(1)
    st, actor = runner.alg.storage, runner.alg.actor
    std = actor.distribution.std_param
    for rows, moved in ((slice(6, 8), False), (slice(0, 6), True)):
        obs = st.observations[:, rows].flatten(0, 1)
        actions = st.actions[:, rows].flatten(0, 1)
        actor(obs, stochastic_output=True)  # builds the distribution at these observations
        log_prob = actor.get_output_log_prob(actions)
        loss = -(st.advantages[:, rows].flatten() * torch.exp(log_prob - log_prob.detach())).mean()
        (grad,) = torch.autograd.grad(loss, std, allow_unused=True)
        assert (grad is not None and grad.abs().max() > 0) == moved


def test_edge_share_draws_that_share_of_forward_targets_from_the_top_of_the_range():
    """``edge_share=0.5``, ``edge_width=0.25`` at a 40 % curriculum of 0-8 m/s (ceiling 3.2): half
    the targets from [2.4, 3.2], the other half uniform over [0, 3.2], a quarter of which is in
    [2.4, 3.2] too; then the standing 5 % zeroed: 0.95 × (0.5 + 0.5 × 0.25) = 0.594 at the top."""
    from scheetah.mdp.commands import CommandConfig, sample

    cfg = CommandConfig(lin_vel_x=(0.0, 8.0), edge_share=0.5, edge_width=0.25)
    x = sample(cfg, 40_000, torch.Generator().manual_seed(0), lin_fraction=0.4)[:, 0]
    assert float(x.max()) <= 3.2 + 1e-6
    assert float((x >= 2.4).float().mean()) == pytest.approx(0.594, abs=0.01)  # 40k draws: sd 0.0025
    uniform = sample(CommandConfig(lin_vel_x=(0.0, 8.0)), 40_000, torch.Generator().manual_seed(0), 0.4)
    assert float((uniform[:, 0] >= 2.4).float().mean()) == pytest.approx(0.95 * 0.25, abs=0.01)


def test_edge_scores_count_the_segments_at_the_top_of_the_range_alone():
    """``curriculum_edge``: of 4 segments with forward targets 0.5, 1.0, 2.5, 3.1 m/s under a
    3.2 m/s ceiling (top quarter from 2.4), the last two are scored for the forward range, at
    their own tracking (0.9 and 0.7: mean 0.8); the yaw range still counts all four."""
    from scheetah.mdp.commands import CommandConfig
    from scheetah.mdp.curriculum import CurriculumScorer

    cfg = CommandConfig(lin_vel_x=(0.0, 8.0), curriculum=True, curriculum_start=0.4, curriculum_edge=True)
    scorer = CurriculumScorer(cfg, 4, episode_length_s=20.0, dt=0.02)
    zero = {"track_lin_vel_xy_exp": torch.zeros(4), "track_ang_vel_z_exp": torch.zeros(4)}
    scorer.open(torch.arange(4), torch.zeros(4), zero, torch.tensor([0.5, 1.0, 2.5, 3.1]))
    gained = {
        "track_lin_vel_xy_exp": torch.tensor([0.0, 0.0, 9.0, 7.0]) * 5.0,
        "track_ang_vel_z_exp": zero["track_ang_vel_z_exp"],
    }
    scorer.close(
        torch.arange(4),
        torch.full((4,), 10.0),
        gained,
        {"track_lin_vel_xy_exp": 5.0, "track_ang_vel_z_exp": 1.0},
    )
    assert scorer.counts == {"lin": 2, "ang": 4}
    assert scorer.sums["lin"] / scorer.counts["lin"] == pytest.approx(0.8)


def test_a_range_waits_for_its_minimum_count_of_scores():
    """``curriculum_min_scores=3``, segments scored one per iteration at 0.9, 0.9, then 0.5 (of
    10 s each, threshold 0.8): the first two iterations decide nothing, the third decides on the
    mean of all three (0.767 < 0.8: no growth), and with 0.9 instead of 0.5 (mean 0.9) it
    grows. With the default minimum of 1 the first 0.9 alone grows it."""
    from scheetah.mdp.commands import CommandConfig
    from scheetah.mdp.curriculum import CurriculumScorer

    weights = {"track_lin_vel_xy_exp": 1.0, "track_ang_vel_z_exp": 1.0}

    def fractions(scores: list[float], minimum: int) -> list[float]:
        cfg = CommandConfig(curriculum=True, curriculum_min_scores=minimum, curriculum_fresh_scores=False)
        scorer = CurriculumScorer(cfg, 1, episode_length_s=20.0, dt=0.02)
        out = []
        for score in scores:
            zero = {k: torch.zeros(1) for k in weights}
            scorer.open(torch.arange(1), torch.zeros(1), zero)
            gained = {k: torch.tensor([10.0 * score]) for k in weights}
            scorer.close(torch.arange(1), torch.full((1,), 10.0), gained, weights)
            scorer.update(weights)
            out.append(round(scorer.state.lin_fraction, 6))
        return out

    assert fractions([0.9, 0.9, 0.5], 3) == [0.1, 0.1, 0.1]
    assert fractions([0.9, 0.9, 0.9], 3) == [0.1, 0.1, 0.2]
    assert fractions([0.9, 0.9, 0.5], 1) == [0.2, 0.3, 0.3]
    with pytest.raises(ValueError, match="curriculum_min_scores"):
        CommandConfig(curriculum_min_scores=0)
