"""Gait analysis from foot contacts: stride, duty factors, footfall order, aerial phases, gait name.

Feet in ``spec.LEGS`` order (FL, FR, RL, RR); the paper writes hind feet as LH/RH and fore feet as
LF/RF. Phases follow Hildebrand: each foot's touchdown as a fraction of the stride, relative to
the left hind foot.

Names, from the touchdown phases of the pairs (front pair FL/FR, rear pair RL/RR):
``pronk`` (all four together), ``bound`` (each pair together, the pairs half a stride apart),
``half-bound`` (one pair together, the other split), ``trot`` (diagonals together), ``pace``
(lateral pairs together), and gallops, where both pairs are split: ``rotary gallop`` when the
footfalls go round the body (the rear lead and the front lead on opposite sides, e.g.
LH→RH→RF→LF, the paper's G2) and ``transverse gallop`` when they cross it (same side, e.g.
LH→RH→LF→RF). Galloping names carry the number of aerial phases per stride (``G1``, ``G2``).
"""

from __future__ import annotations

import numpy as np

PAPER_NAMES = {"FL": "LF", "FR": "RF", "RL": "LH", "RR": "RH"}
LEGS = ("FL", "FR", "RL", "RR")


def clean(contact: np.ndarray, max_gap: int = 2, min_stance: int = 3) -> np.ndarray:
    """Bridge contact gaps of up to ``max_gap`` samples (the soft contact's bounces, as the
    environment's foot timers do) and drop stances shorter than ``min_stance`` samples (taps)."""
    c = np.asarray(contact, dtype=bool).copy()
    for i in range(c.shape[1]):
        col = c[:, i]
        for value, limit in ((False, max_gap), (True, min_stance - 1)):
            runs = np.flatnonzero(np.diff(np.r_[-1, col.astype(int), -1]) != 0)
            for a, b in zip(runs[:-1], runs[1:], strict=True):
                inner = 0 < a and b < len(col)  # runs touching the record's ends are left alone
                if inner and col[a] == value and b - a <= limit:
                    col[a:b] = not value
        c[:, i] = col
    return c


def touchdowns(contact: np.ndarray) -> list[np.ndarray]:
    """Indices at which each foot lands: (T, 4) bool -> 4 arrays of step indices."""
    c = contact.astype(bool)
    down = c[1:] & ~c[:-1]
    return [np.nonzero(down[:, i])[0] + 1 for i in range(c.shape[1])]


def _circ(x: np.ndarray | float) -> np.ndarray | float:
    """Phase difference wrapped to [-0.5, 0.5)."""
    return (np.asarray(x) + 0.5) % 1.0 - 0.5


def _circular_mean(phases: np.ndarray) -> float:
    angle = np.angle(np.exp(2j * np.pi * phases).mean())
    return float((angle / (2 * np.pi)) % 1.0)


def analyse(contact: np.ndarray, dt: float, together: float = 0.06) -> dict:
    """Gait of a (T, 4) contact record sampled every ``dt`` seconds.

    ``together``: two feet whose touchdowns are within this fraction of a stride land "together".
    """
    contact = clean(contact)
    downs = touchdowns(contact)
    ref = downs[LEGS.index("RL")]
    if min(len(d) for d in downs) < 3 or len(ref) < 3:
        return {"gait": "none", "reason": "fewer than 3 touchdowns of some foot", "strides": 0}
    period = float(np.median(np.diff(ref)))
    phases = []
    for d in downs:
        rel = []
        for t in d:
            prev = ref[ref <= t]
            if len(prev):
                rel.append((t - prev[-1]) / period)
        phases.append(_circular_mean(np.array(rel) % 1.0) if rel else float("nan"))
    phase = dict(zip(LEGS, phases, strict=True))
    duty = contact.mean(0)
    # aerial phases: runs of all-feet-off inside whole strides, counted per stride
    first, last = ref[0], ref[-1]
    window = contact[first:last]
    airborne = ~window.any(1)
    runs = int(np.sum(airborne[1:] & ~airborne[:-1]) + (airborne[0] if len(airborne) else 0))
    strides = len(ref) - 1
    aerial = runs / strides if strides else 0.0
    front = abs(_circ(phase["FL"] - phase["FR"]))
    rear = abs(_circ(phase["RL"] - phase["RR"]))
    diag = (
        abs(_circ(phase["FL"] - phase["RR"])) < together and abs(_circ(phase["FR"] - phase["RL"])) < together
    )
    lateral = (
        abs(_circ(phase["FL"] - phase["RL"])) < together and abs(_circ(phase["FR"] - phase["RR"])) < together
    )
    front_together, rear_together = front < together, rear < together
    if front_together and rear_together:
        fore_hind = abs(_circ(phase["FL"] - phase["RL"]))
        name = "pronk" if fore_hind < together else "bound"
    elif diag and not lateral:
        name = "trot"
    elif lateral and not diag:
        name = "pace"
    elif front_together or rear_together:
        name = "half-bound"
    else:
        # both pairs split: which foot of each pair lands first (the lead lands second)
        rear_first = "RL" if _circ(phase["RR"] - phase["RL"]) > 0 else "RR"
        front_first = "FL" if _circ(phase["FR"] - phase["FL"]) > 0 else "FR"
        rear_lead = "RR" if rear_first == "RL" else "RL"
        front_lead = "FR" if front_first == "FL" else "FL"
        same_side = rear_lead[1] == front_lead[1]
        kind = "transverse gallop" if same_side else "rotary gallop"
        name = f"{kind} (G{int(round(aerial))})"
    order = sorted(LEGS, key=lambda leg: phase[leg] % 1.0)
    return {
        "gait": name,
        "stride_s": period * dt,
        "stride_hz": 1.0 / (period * dt),
        "strides": strides,
        "duty_factor": dict(zip(LEGS, map(float, duty), strict=True)),
        "phase": phase,
        "footfall_order": [PAPER_NAMES[leg] for leg in order],
        "aerial_phases_per_stride": aerial,
        "pair_offsets": {"front": front, "rear": rear},
    }


def synthetic(
    phases: dict[str, float], duty: float, period_s: float, seconds: float, dt: float
) -> np.ndarray:
    """A (T, 4) contact record of an ideal gait: each foot lands at its phase of every stride and
    stays down for ``duty`` of it. For known-answer tests of :func:`analyse`."""
    t = np.arange(int(round(seconds / dt))) * dt
    out = np.zeros((len(t), 4), dtype=bool)
    for i, leg in enumerate(LEGS):
        u = (t / period_s - phases[leg]) % 1.0
        out[:, i] = u < duty
    return out
