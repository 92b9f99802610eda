"""Gait analysis from foot contacts: stride, duty factors, footfall order, aerial phases, gait name.

Feet in ``spec.LEGS`` order (FL, FR, RL, RR); the paper writes hind feet as LH/RH and fore feet as
LF/RF. Phases follow Hildebrand: each foot's touchdown as a fraction of the stride, relative to
the left hind foot.

Names, from the touchdown phases of the pairs (front pair FL/FR, rear pair RL/RR):
``pronk`` (all four together), ``bound`` (each pair together, the pairs half a stride apart),
``half-bound`` (one pair together, the other split), ``trot`` (diagonals together), ``pace``
(lateral pairs together), ``walk`` (symmetric, four beats: each pair half a stride apart, the
diagonals split), and gallops, where both pairs are split: ``rotary gallop`` when the
footfalls go round the body (the rear lead and the front lead on opposite sides, e.g.
LH→RH→RF→LF, the paper's G2) and ``transverse gallop`` when they cross it (same side, e.g.
LH→RH→LF→RF). Gallops carry the kind of their flights (the gallop classification the paper
cites): a flight that starts when a fore foot leaves the floor is *gathered* (the legs swing
under the body towards the hind landing), one that starts when a hind foot leaves is *extended*
(the legs stretch out towards the fore landing). ``G0``: no flight; ``GG``: gathered only;
``GE``: extended only; ``G2``: both in every stride.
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


def _phases(downs: list[np.ndarray], ref: np.ndarray, period: float) -> dict[str, float]:
    """Each foot's touchdown phase: the circular mean of its touchdowns' fractions of a stride
    after the last touchdown of ``ref`` (the left hind foot); NaN for a foot with none after it."""
    phases = []
    for d in downs:
        rel = []
        for t in d:
            prev = ref[ref <= t]
            if len(prev):
                rel.append((t - prev[-1]) / period)
        phases.append(_circular_mean(np.array(rel) % 1.0) if rel else float("nan"))
    return dict(zip(LEGS, phases, strict=True))


def _flights(contact: np.ndarray, ref: np.ndarray) -> tuple[int, int, int]:
    """Aerial phases inside whole strides (between ``ref``'s first and last touchdowns), each typed
    by the last feet to leave the floor: (strides, gathered flights, extended flights)."""
    window = contact[ref[0] : ref[-1]]
    airborne = ~window.any(1)
    starts = np.flatnonzero(airborne[1:] & ~airborne[:-1]) + 1
    gathered = extended = 0
    for a in starts:
        left = [i for i in range(4) if window[a - 1, i]]
        if any(LEGS[i][0] == "F" for i in left):
            gathered += 1
        else:
            extended += 1
    return len(ref) - 1, gathered, extended


def _gallop(phase: dict[str, float], per_stride: dict[str, float]) -> str:
    """Both pairs split: rotary or transverse by the leads (which foot of each pair lands first;
    the lead lands second), and the kind of its flights."""
    rear_first = "RL" if _circ(phase["RR"] - phase["RL"]) > 0 else "RR"
    front_first = "FL" if _circ(phase["FR"] - phase["FL"]) > 0 else "FR"
    rear_lead = "RR" if rear_first == "RL" else "RL"
    front_lead = "FR" if front_first == "FL" else "FL"
    same_side = rear_lead[1] == front_lead[1]
    kind = "transverse gallop" if same_side else "rotary gallop"
    g, e = per_stride["gathered"] >= 0.5, per_stride["extended"] >= 0.5
    suspension = "G2" if g and e else "GG" if g else "GE" if e else "G0"
    return f"{kind} ({suspension})"


def _name(phase: dict[str, float], per_stride: dict[str, float], together: float) -> tuple[str, float, float]:
    """The gait's name from the touchdown phases, and the front and rear pairs' offsets."""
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
    elif front > 0.4 and rear > 0.4:
        # a symmetric gait whose diagonals and laterals are both split: the four-beat walk
        name = "walk"
    else:
        name = _gallop(phase, per_stride)
    return name, front, rear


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
    phase = _phases(downs, ref, period)
    duty = contact.mean(0)
    strides, gathered, extended = _flights(contact, ref)
    aerial = (gathered + extended) / strides if strides else 0.0
    per_stride = {"gathered": gathered / strides, "extended": extended / strides}
    name, front, rear = _name(phase, per_stride, together)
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
        "suspensions_per_stride": per_stride,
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


def diagram(contact: np.ndarray, dt: float, path, title: str = "") -> None:
    """The paper's gait diagram: LH, RH, LF, RF rows, stances as bars, flights shaded."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    c = clean(contact)
    rows = ["RL", "RR", "FL", "FR"]  # LH, RH, LF, RF
    t = np.arange(len(c)) * dt
    fig, ax = plt.subplots(figsize=(9, 2.4))
    air = ~c.any(1)
    for a, b in _runs(air):
        ax.axvspan(t[a], t[b - 1] + dt, color="0.85", lw=0)
    for row, leg in enumerate(rows):
        for a, b in _runs(c[:, LEGS.index(leg)]):
            ax.broken_barh([(t[a], (b - a) * dt)], (row - 0.35, 0.7), color="0.15")
    ax.set_yticks(range(4), [PAPER_NAMES[leg] for leg in rows])
    ax.set_ylim(-0.6, 3.6)
    ax.invert_yaxis()
    ax.set_xlabel("time (s)")
    ax.set_title(title or "gait diagram (grey: all feet in the air)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    edges = np.flatnonzero(np.diff(np.r_[0, mask.astype(int), 0]))
    return list(zip(edges[::2], edges[1::2], strict=True))
