"""The velocity curriculum's scoring: what share of its tracking reward each robot earned.

Each robot has one open curriculum segment at a time: its episode (``curriculum_score`` =
``episode``, the paper) or its command target's ``resample_s`` (``segment``). When a segment ends,
its tracking reward over the maximum it could have earned is added to its range's score; once per
training iteration the mean score grows the range (``Curriculum.update``) and the scores restart.
The environment tells the scorer when segments open and close; nothing here reads the logger.
"""

from __future__ import annotations

import torch

from scheetah.mdp.commands import CommandConfig, Curriculum, edge_floor

TRACKING = (("lin", "track_lin_vel_xy_exp"), ("ang", "track_ang_vel_z_exp"))
"""The curriculum's two ranges and the tracking term that scores each."""


class CurriculumScorer:
    """Scores of ``num_envs`` robots' segments for the linear and the angular range."""

    def __init__(self, cfg: CommandConfig, num_envs: int, episode_length_s: float, dt: float):
        self.cfg, self.episode_length_s, self.dt = cfg, episode_length_s, dt
        start = cfg.curriculum_start if cfg.curriculum else 1.0
        self.state = Curriculum(lin_fraction=start, ang_fraction=start)
        self.sums = {"lin": 0.0, "ang": 0.0}
        self.counts = {"lin": 0, "ang": 0}
        self.epoch = {"lin": 0, "ang": 0}  # bumped when that range grows
        # Each robot's open segment: the range epoch its target was drawn under, its start time and
        # the tracking sums at its start.
        self.start_epoch = {k: torch.zeros(num_envs, dtype=torch.long) for k in ("lin", "ang")}
        self.t0 = torch.zeros(num_envs)
        self.base = {k: torch.zeros(num_envs) for k in ("lin", "ang")}
        self.at_edge = torch.zeros(num_envs, dtype=torch.bool)
        """Robots whose open segment's forward target is in the top of its range (``edge_width``)."""
        share = cfg.curriculum_evaluators
        k = max(1, round(share * num_envs)) if share > 0 else 0
        self.evaluators = torch.zeros(num_envs, dtype=torch.bool)
        """Robots that act on the mean action and alone are scored (``curriculum_evaluators``)."""
        self.evaluators[num_envs - k :] = True

    def open(self, ids: torch.Tensor, now: torch.Tensor, episode_sums: dict[str, torch.Tensor],
             target_x: torch.Tensor | None = None) -> None:  # fmt: skip
        """Start the segments of robots ``ids`` whose targets were just drawn, at times ``now``;
        ``target_x``, their forward targets, says which lie in the top of the range."""
        self.t0[ids] = now
        if target_x is not None and self.cfg.curriculum_edge:
            self.at_edge[ids] = target_x >= edge_floor(self.cfg, self.state.lin_fraction)
        for key, term in TRACKING:
            self.start_epoch[key][ids] = self.epoch[key]
            if term in episode_sums:
                self.base[key][ids] = episode_sums[term][ids]

    def never_fresh(self) -> None:
        """Mark every open segment as drawn under no range: it will not be scored."""
        for key, _ in TRACKING:
            self.start_epoch[key][:] = -1

    def close(self, ids: torch.Tensor, now: torch.Tensor, episode_sums: dict[str, torch.Tensor],
              weights: dict[str, float], fell: torch.Tensor | None = None) -> None:  # fmt: skip
        """Score the ending segments of ``ids``: tracking reward over its maximum. A segment that
        ran its course (new target, time-out) is scored over its length; one cut by a fall
        (``fell``) over the length it would have run, so the fall loses the rest. With fresh
        scores, only segments whose targets were drawn under the current range count."""
        c = self.cfg
        elapsed = now - self.t0[ids]
        if fell is not None and fell.any():
            left = self.episode_length_s - self.t0[ids]
            if c.curriculum_score == "segment":
                left = torch.minimum(left, torch.tensor(c.resample_s))
            elapsed = torch.where(fell, left, elapsed)
        for key, term in TRACKING:
            scored = torch.ones(len(ids), dtype=torch.bool)
            if c.curriculum_fresh_scores:  # only targets drawn under the current range
                scored = self.start_epoch[key][ids] == self.epoch[key]
            if c.curriculum_evaluators > 0:
                scored = scored & self.evaluators[ids]
            if key == "lin" and c.curriculum_edge:
                scored = scored & self.at_edge[ids]
            weight = weights.get(term, 0.0)
            if weight:
                gained = episode_sums[term][ids] - self.base[key][ids]
                self.sums[key] += float((gained / (weight * elapsed.clamp_min(self.dt)))[scored].sum())
            self.counts[key] += int(scored.sum())

    def update(self, weights: dict[str, float]) -> dict[str, float]:
        """Grow the ranges from the segments scored since the last decision (called once per
        training iteration; a range with fewer than ``curriculum_min_scores`` scored segments waits
        and keeps them for the next call); the curriculum's state for logging, with each range's
        score when scored."""
        c = self.cfg
        scores: dict[str, float | None] = {}
        if c.curriculum:
            for key, term in TRACKING:
                n = self.counts[key]
                enough = n >= c.curriculum_min_scores
                scores[key] = self.sums[key] / n if weights.get(term, 0.0) and enough else None
            before = (self.state.lin_fraction, self.state.ang_fraction)
            self.state.update(c, scores["lin"], scores["ang"])
            self.epoch["lin"] += int(self.state.lin_fraction != before[0])
            self.epoch["ang"] += int(self.state.ang_fraction != before[1])
        for key in ("lin", "ang"):
            if not 0 < self.counts[key] < c.curriculum_min_scores:  # else its scores wait for more
                self.sums[key], self.counts[key] = 0.0, 0
        logged = {
            "Curriculum/lin_fraction": self.state.lin_fraction,
            "Curriculum/ang_fraction": self.state.ang_fraction,
            "Curriculum/max_lin_vel_x": c.lin_vel_x[1] * self.state.lin_fraction,
            "Curriculum/max_ang_vel_z": c.ang_vel_z[1] * self.state.ang_fraction,
        }
        # The scores say whether a range waits for fresh episodes (score above its threshold, no
        # fresh episode ended yet) or for the policy (score under it); absent: no episode scored.
        for key, score in scores.items():
            if score is not None:
                logged[f"Curriculum/{key}_score"] = score
        return logged
