"""The spine policies against the project's targets (issue 6), the first table of report.md, set
from the paper's numbers (:mod:`scheetah.eval.paper`): "must reach" is in the main its MuJoCo
result and "aim" its Isaac result; each row's function says where it differs.
"""

from __future__ import annotations

from scheetah.eval.paper import FIGURE8, PITCH_RANGE, RIGHTING, TOP_SPEED, TOP_SPEED_GAIN, TURN

RIGHTING_CASES = (
    ("pitch90", "pitch 90°"),
    ("roll135_pitch45", "roll 135°, pitch 45°"),
    ("roll180", "roll 180°"),
)
"""The drops of the paper's righting table, with their labels."""


def _percents(values) -> str:
    return " / ".join(f"{100 * v:.0f}" for v in values)


class _Rows(list):
    """Target rows: (target, here, must reach, aim, status)."""

    def add(self, name: str, here: str | None, must: str, aim: str, ok_must: bool, ok_aim: bool) -> None:
        if here is None:
            status = "no policy"
        else:
            status = "aim reached" if ok_aim else "reached" if ok_must else "not reached"
        self.append((name, here or "—", must, aim, status))


def _speed_targets(rows: _Rows, sp: dict | None, sr: dict | None) -> None:
    must, aim = TOP_SPEED["spine"]["mujoco"], TOP_SPEED["spine"]["isaac"]
    g2 = "rotary gallop (G2)"
    name, must_s, aim_s = "top speed, spine (m/s)", f"≥ {must}, {g2}", f"≥ {aim}"
    if sp:
        top, is_g2 = sp["top_speed"], sp["gait"] == g2
        rows.add(name, f"{top:.2f}, {sp['gait']}", must_s, aim_s, top >= must and is_g2, top >= aim and is_g2)
    else:
        rows.add(name, None, must_s, aim_s, False, False)
    # the lower of the paper's two gains must be reached, the higher is the aim
    must, aim = TOP_SPEED_GAIN["isaac"], TOP_SPEED_GAIN["mujoco"]
    gain = sp["top_speed"] / sr["top_speed"] - 1.0 if sp and sr and sr["top_speed"] > 0 else None
    here = None if gain is None else f"{100 * gain:+.1f} %"
    ok = gain is not None
    rows.add("top speed gain, spine over rigid", here, f"≥ +{100 * must:.0f} %", f"≥ +{100 * aim:.0f} %",
             ok and gain >= must, ok and gain >= aim)  # fmt: skip


def _turn_targets(rows: _Rows, tu: dict | None) -> None:
    for key, name in (("in_place", "in-place turn"), ("moving", "turn at 1 m/s")):
        must, aim = TURN["spine"][key]["mujoco"], TURN["spine"][key]["isaac"]
        v = tu[key] if tu else None
        here = None if v is None else f"{v:.2f}"
        ok = v is not None
        rows.add(f"{name}, spine (rad/s)", here, f"≥ {must}", f"≥ {aim}", ok and v >= must, ok and v >= aim)


def _figure8_target(rows: _Rows, f8: dict | None) -> None:
    """The 2.0 m/s lap: the paper's rigid lap must be matched, its spine lap is the aim (times to
    0.1 s)."""
    (must_t, must_e, _), (aim_t, aim_e, _) = (FIGURE8[robot]["2.0"] for robot in ("rigid", "spine"))
    must_t, aim_t = round(must_t, 1), round(aim_t, 1)
    lap = (f8 or {}).get("2.0")
    done = bool(lap) and lap["time"] is not None
    here = None if not f8 else f"{lap['time']:.2f} s, {lap['path_error']:.3f} m" if done else "no lap"
    must_ok = done and lap["time"] <= must_t and lap["path_error"] <= must_e
    aim_ok = done and lap["time"] <= aim_t and lap["path_error"] <= aim_e
    rows.add("figure-8 at 2.0 m/s, spine", here, f"≤ {must_t} s, ≤ {must_e} m", f"≤ {aim_t} s, ≤ {aim_e} m",
             must_ok, aim_ok)  # fmt: skip


def _righting_target(rows: _Rows, rg: dict | None) -> None:
    cases = [case for case, _ in RIGHTING_CASES]
    must = [RIGHTING["spine"][c]["mujoco"] for c in cases]
    aim = [RIGHTING["spine"][c]["isaac"] for c in cases]
    aim_s = f"≥ {_percents(aim[:1])} % each" if len(set(aim)) == 1 else f"≥ {_percents(aim)} %"
    here = rg and " / ".join(f"{rg[c]:.0%}" for c in cases)
    must_ok = bool(rg) and all(rg[c] >= m for c, m in zip(cases, must, strict=True))
    aim_ok = bool(rg) and all(rg[c] >= a for c, a in zip(cases, aim, strict=True))
    rows.add(
        "righting, spine (90° / 135°+45° / 180°)", here, f"≥ {_percents(must)} %", aim_s, must_ok, aim_ok
    )


def _pitch_target(rows: _Rows, sp: dict | None) -> None:
    """Flexion (the negative side) at least 1.5 times extension; the aim, the paper's MuJoCo range
    within 0.15 rad at each end."""
    low, high = PITCH_RANGE["mujoco"]
    pitch = sp.get("pitch_range") if sp else None
    if pitch:
        flex, ext = -pitch[0], pitch[1]
        here = f"[{pitch[0]:.2f}, {pitch[1]:.2f}]"
        must_ok = flex > 0 and flex >= 1.5 * max(ext, 0.0)
        aim_ok = abs(pitch[0] - low) <= 0.15 and abs(pitch[1] - high) <= 0.15
    else:
        here, must_ok, aim_ok = None, False, False
    rows.add("pitch spine range while galloping (rad)", here, "flexion ≥ 1.5 × extension",
             f"about [{low}, {high}]", must_ok, aim_ok)  # fmt: skip


def targets(r: dict) -> list[tuple[str, str, str, str, str]]:
    """The spine policies against the project's targets: (target, here, must reach, aim, status),
    status one of "aim reached", "reached", "not reached", "no policy". "Must reach" is the paper's
    MuJoCo result, "aim" its Isaac result; the pitch aim (the paper's [-0.6, 0.3] rad) counts as met
    within 0.15 rad at each end. Pitch flexion is the negative side of the spine's pitch range."""
    rows = _Rows()
    sp = r.get("speed-spine")
    _speed_targets(rows, sp, r.get("speed-rigid"))
    _turn_targets(rows, r.get("turn-spine"))
    _figure8_target(rows, r.get("figure8-spine"))
    _righting_target(rows, r.get("righting-spine"))
    _pitch_target(rows, sp)
    return list(rows)
