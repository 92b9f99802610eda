"""The paper's numbers, written once: section IV of the paper as docs/paper.md gives it ("The
experiments and their numbers"). The report (``scheetah eval all``) sets its tables and the spine
policies' targets from these.

Each measurement is given for both simulators the paper ran, ``"isaac"`` (Isaac Sim, where it
trained) and ``"mujoco"`` (the same policies, without fine-tuning); Isaac's "> 98 %" and "< 1 %"
are 0.98 and 0.01. The rigid robot's turning rates are the ones the paper's gains over rigid give.
"""

from __future__ import annotations

TOP_SPEED = {  # m/s, IV-A
    "spine": {"isaac": 6.9, "mujoco": 6.0},
    "rigid": {"isaac": 6.0, "mujoco": 4.8},
}

TOP_SPEED_GAIN = {"isaac": 0.15, "mujoco": 0.25}
"""The spine's top-speed gain over rigid, as the paper gives it."""

PITCH_RANGE = {"isaac": (-0.5, 0.25), "mujoco": (-0.6, 0.3)}
"""The spine robot's pitch spine angle while galloping, rad (IV-A)."""

TURN = {  # rad/s, IV-B.1: in place and while tracking v_x = 1 m/s
    "spine": {"in_place": {"isaac": 7.2, "mujoco": 5.3}, "moving": {"isaac": 7.8, "mujoco": 6.6}},
    "rigid": {"in_place": {"isaac": 6.2, "mujoco": 3.3}, "moving": {"isaac": 6.35, "mujoco": 3.6}},
}

FIGURE8 = {  # IV-B.2, MuJoCo only: (lap time s, path error m, velocity error m/s) by v_x
    "spine": {
        "1.0": (14.695, 0.036, 0.118),
        "1.5": (10.535, 0.035, 0.113),
        "2.0": (8.510, 0.034, 0.139),
        "2.5": (7.565, 0.046, 0.393),
    },
    "rigid": {
        "1.0": (16.995, 0.039, 0.118),
        "1.5": (11.655, 0.037, 0.187),
        "2.0": (9.220, 0.044, 0.251),
        "2.5": (8.000, 0.059, 0.457),
    },
}

RIGHTING = {  # IV-C, success fractions of drops from 2 m by starting orientation
    "spine": {
        "pitch90": {"isaac": 0.98, "mujoco": 0.96},
        "roll135_pitch45": {"isaac": 0.98, "mujoco": 0.90},
        "roll180": {"isaac": 0.98, "mujoco": 0.88},
    },
    "rigid": {
        "pitch90": {"isaac": 0.60, "mujoco": 0.05},
        "roll135_pitch45": {"isaac": 0.25, "mujoco": 0.28},
        "roll180": {"isaac": 0.01, "mujoco": 0.01},
    },
}
