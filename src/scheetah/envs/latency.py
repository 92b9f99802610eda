"""Action latency: each robot's motors receive the policy's action a few control steps late.

A real control loop measures, computes and sends its command over a bus; the joint targets of
step t reach the motors at step t + d. Training with a per-robot delay d drawn at every reset
(uniform over ``latency_steps``) teaches the policy to act on a state that is d steps old.
"""

from __future__ import annotations

import torch


class ActionDelay:
    """A ring of the last ``max_delay + 1`` actions per robot; :meth:`push` returns the one each
    robot's delay selects."""

    def __init__(self, num_envs: int, num_actions: int, steps: tuple[int, int], generator: torch.Generator):
        lo, hi = int(steps[0]), int(steps[1])
        if not 0 <= lo <= hi:
            raise ValueError(f"latency_steps {steps}: need 0 <= low <= high")
        self.low, self.high = lo, hi
        self.generator = generator
        self.ring = torch.zeros(hi + 1, num_envs, num_actions)
        self.head = 0
        self.delay = torch.zeros(num_envs, dtype=torch.long)
        self._rows = torch.arange(num_envs)

    def reset(self, ids: torch.Tensor, hold: torch.Tensor | None = None, strength: float = 1.0) -> None:
        """New delays for robots ``ids``, up to ``strength`` of the way from the low to the high
        end (a curriculum's share); their pending actions become ``hold`` (default zero: the default
        pose), so that a reset never replays an action of the episode before."""
        if len(ids) == 0:
            return
        high = self.low + int((self.high - self.low) * strength + 0.5)  # to the nearest, halves up
        self.delay[ids] = torch.randint(self.low, high + 1, (len(ids),), generator=self.generator)
        self.ring[:, ids] = 0.0 if hold is None else hold[ids]

    def push(self, action: torch.Tensor) -> torch.Tensor:
        """Store this step's action; return, per robot, the action of ``delay`` steps ago."""
        size = self.ring.shape[0]
        self.head = (self.head + 1) % size
        self.ring[self.head] = action
        slot = (self.head - self.delay) % size
        return self.ring[slot, self._rows]
