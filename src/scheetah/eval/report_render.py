"""report.md from the results of ``scheetah eval all``: per experiment, spine against rigid against
the paper's MuJoCo and Isaac numbers (:mod:`scheetah.eval.paper`), plots inline.

:func:`render` only reads: the results and which plots lie in the out folder. Each experiment's
section is the function its registry entry names (:mod:`scheetah.eval.registry`).
"""

from __future__ import annotations

from pathlib import Path

from scheetah.eval.paper import FIGURE8, RIGHTING, TOP_SPEED, TURN
from scheetah.eval.registry import EXPERIMENTS
from scheetah.eval.report_targets import RIGHTING_CASES, targets
from scheetah.robot import spec

ROBOTS = ("spine", "rigid")


def _num(v, fmt="{:.2f}") -> str:
    return "—" if v is None else fmt.format(v)


def _stride(x: dict | None) -> str:
    g = (x or {}).get("gait_detail") or {}
    return f"{g['stride_s']:.2f} s ({g['stride_hz']:.1f} Hz)" if g.get("stride_s") else "—"


def _busiest(x: dict | None) -> str:
    b = (x or {}).get("busiest_motor")
    if not b:
        return "—"
    return (
        f"{b['joint']}: {100 * b['at_torque_limit']:.0f} % of the time on the torque-speed line, "
        f"p99 speed {b['speed_p99']:.1f} of {b['speed_limit']:.0f} rad/s"
    )


def _fastest_held(result: dict | None, case: str = "moving") -> dict | None:
    """The ``case`` sweep's (moving or in_place) fastest target held by at least half the trials (as
    the speed table's stride), or by any where the trial count is not recorded."""
    trials = ((result or {}).get("config") or {}).get("trials") or 1
    rows = [t for t in (result or {}).get(f"{case}_targets", []) if t.get("held", 0) * 2 >= trials]
    return max(rows, key=lambda t: t["achieved_mean"]) if rows else None


def _sideways(result: dict | None) -> tuple[float, float] | None:
    """Forward speed and centripetal acceleration of the moving sweep's fastest held target."""
    best = _fastest_held(result, "moving")
    if not best or "centripetal_accel" not in best:
        return None
    return best["forward_speed"], best["centripetal_accel"]


def _com_line(robot: str, result: dict | None) -> str | None:
    """Where the centre of mass went in each sweep's fastest held turn (results that record ``com_speed``)."""
    parts = []
    for case, name in (("in_place", "in place"), ("moving", "at 1 m/s")):
        best = _fastest_held(result, case)
        if best and best.get("com_speed") is not None:
            parts.append(
                f"{name} {best['com_speed']:.2f} m/s (base forward {best['forward_speed']:.2f}, "
                f"{best['achieved_mean']:.2f} rad/s)"
            )
    if not parts:
        return None
    return f"- {robot}, the centre of mass's speed in the fastest held turn: " + "; ".join(parts) + "."


def _plots(out: Path, experiment: str, results: dict) -> list[str]:
    lines = []
    if experiment == "righting" and (out / "righting-compare.png").exists():
        lines.append("![righting, spine against rigid](righting-compare.png)")
    for robot in ROBOTS:
        key = f"{experiment}-{robot}"
        if results.get(key):
            for name in EXPERIMENTS[experiment].plots:
                if (out / key / name).exists():
                    lines.append(f"![{key} {name}]({key}/{name})")
    return lines + [""] if lines else []


def _ran(r: dict, experiment: str) -> bool:
    return any(f"{experiment}-{robot}" in r for robot in ROBOTS)


def speed_section(r: dict, out: Path) -> list[str]:
    if not _ran(r, "speed"):
        return []
    lines = [
        "## Top speed (m/s)",
        "",
        "| | here | paper, MuJoCo | paper, Isaac | gait here | stride here | pitch range here (rad) "
        "| busiest motor here |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for robot in ROBOTS:
        x = r.get(f"speed-{robot}")
        p = TOP_SPEED[robot]
        pitch = x.get("pitch_range") if x else None
        pitch_s = f"[{pitch[0]:.2f}, {pitch[1]:.2f}]" if pitch else "—"
        lines.append(
            f"| {robot} | {_num(x and x['top_speed'])} | {p['mujoco']} | {p['isaac']} | "
            f"{x['gait'] if x else 'no policy'} | {_stride(x)} | {pitch_s} | {_busiest(x)} |"
        )
    lines += [
        "",
        "Stride and busiest motor at the highest target most trials held. The busiest motor is the "
        "joint most often at 95 % of the torque its DC motor's torque-speed line allows, with its "
        "99th-percentile speed against the no-load speed.",
    ]
    for robot in ROBOTS:
        rows = [t for t in (r.get(f"speed-{robot}") or {}).get("targets", []) if t.get("stride_hz")]
        if rows:
            cells = ", ".join(f"{t['target']:.1f} → {t['stride_hz']:.1f}" for t in rows)
            lines.append(f"- Stride frequency of {robot} by target (m/s → Hz): {cells}.")
    return lines + [""] + _plots(out, "speed", r)


def _turn_notes(r: dict) -> list[str]:
    """Below the turning table: each robot's sideways push and centre of mass, and the forward rule."""
    lines = []
    for robot in ROBOTS:
        moving = TURN[robot]["moving"]["mujoco"]  # at 1 m/s: v ω = ω m/s²
        push = _sideways(r.get(f"turn-{robot}"))
        if push:
            lines.append(
                f"- {robot} at 1 m/s, the fastest held turn: forward {push[0]:.2f} m/s, centripetal "
                f"acceleration {push[1]:.2f} m/s² (the paper's {robot} turn, {moving} rad/s at 1 m/s, "
                f"needs {moving} m/s²)."
            )
        com = _com_line(robot, r.get(f"turn-{robot}"))
        if com:
            lines.append(com)
    tolerances = {
        (r.get(f"turn-{robot}") or {}).get("config", {}).get("forward_tolerance") for robot in ROBOTS
    }
    tolerances.discard(None)
    if len(tolerances) == 1 and (tol := tolerances.pop()) >= 0:
        lines.append(
            f"- At 1 m/s a target is held only with the mean forward speed within {100 * tol:.0f} % "
            'of the command (the paper turns "while tracking v_x = 1 m/s").'
        )
    return lines


def turn_section(r: dict, out: Path) -> list[str]:
    if not _ran(r, "turn"):
        return []
    lines = [
        "## Turning: highest held yaw rate (rad/s)",
        "",
        "| | in place | paper MuJoCo / Isaac | at 1 m/s | paper MuJoCo / Isaac |",
        "| --- | --- | --- | --- | --- |",
    ]
    for robot in ROBOTS:
        x = r.get(f"turn-{robot}")
        pi, pm = TURN[robot]["in_place"], TURN[robot]["moving"]
        lines.append(
            f"| {robot} | {_num(x and x['in_place'])} | {pi['mujoco']} / {pi['isaac']} | "
            f"{_num(x and x['moving'])} | {pm['mujoco']} / {pm['isaac']} |"
        )
    return lines + _turn_notes(r) + [""] + _plots(out, "turn", r)


def figure8_section(r: dict, out: Path) -> list[str]:
    if not _ran(r, "figure8"):
        return []
    from scheetah.eval.figure8 import RAMP_ACCEL, exact_lap_time

    lines = [
        "## Figure-8 (time s / path error m / velocity error m/s)",
        "",
        "| v_x | spine here | spine paper | rigid here | rigid paper |",
        "| --- | --- | --- | --- | --- |",
    ]
    speeds = tuple(FIGURE8["spine"])
    for vx in speeds:
        cells = []
        for robot in ROBOTS:
            x = (r.get(f"figure8-{robot}") or {}).get(vx)
            here = [_num(x and x["time"]), _num(x and x["path_error"], "{:.3f}")]
            here.append(_num(x and x["velocity_error"], "{:.3f}"))
            p = FIGURE8[robot][vx]
            cells += [" / ".join(here), f"{p[0]} / {p[1]} / {p[2]}"]
        lines.append(f"| {vx} | " + " | ".join(cells) + " |")
    notes = []
    for robot in ROBOTS:
        x = (r.get(f"figure8-{robot}") or {}).get("2.0")
        if x and x.get("path_error_worst") is not None:
            notes.append(
                f"{robot} {x['completed']} of {x['trials']} laps, worst {x['path_error_worst']:.3f} m"
            )
    exact = " / ".join(f"{exact_lap_time(float(v)):.2f}" for v in speeds)
    lines += [
        "",
        "Time: the median lap; errors: the mean over the laps"
        + (". At 2.0 m/s: " + "; ".join(notes) if notes else "")
        + f". From the stand, the command ramping at {RAMP_ACCEL:g} m/s², a robot that ran exactly"
        f" v_x would take {exact} s: a faster lap runs faster than commanded.",
    ]
    return lines + [""] + _plots(out, "figure8", r)


def righting_section(r: dict, out: Path) -> list[str]:
    if not _ran(r, "righting"):
        return []
    lines = [
        "## Aerial self-righting from 2 m (success)",
        "",
        "| orientation | spine here | spine paper MuJoCo / Isaac | rigid here | rigid paper MuJoCo / Isaac |",
        "| --- | --- | --- | --- | --- |",
    ]
    for case, label in RIGHTING_CASES:
        cells = []
        for robot in ROBOTS:
            x = r.get(f"righting-{robot}")
            p = RIGHTING[robot][case]
            cells += [_num(x and x[case], "{:.0%}"), f"{p['mujoco']:.0%} / {p['isaac']:.0%}"]
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    return lines + [""] + _plots(out, "righting", r)


def _robust_tables(r: dict, prefix: str, task: str, speed: str) -> list[str]:
    """One robustness table (``prefix`` robust or robust-turn), spine and rigid side by side."""
    from scheetah.eval.robust import command_text, report_rows

    found = [x for x in (r.get(f"{prefix}-spine"), r.get(f"{prefix}-rigid")) if x]
    if not found:
        return []
    x = found[0]
    trials = " / ".join(sorted({str(y["trials"]) for y in found}))
    lines = [
        f"### {task} policies",
        "",
        f"{trials} trials (robots) per row. The command ramps at {x['config']['accel']:g} m/s² (rad/s²) "
        f"and holds, {x['seconds']:g} s in all (jump: the fastest command given at once); the mean "
        f"speed is over the last {x['window_s']:g} s and the robots that neither fell nor diverged.",
        "",
        f"| condition | command | spine falls | spine {speed} | rigid falls | rigid {speed} |",
        "| --- | --- | --- | --- | --- | --- |",
        *report_rows(r, prefix),
        "",
    ]
    diverged = [
        f"{y['robot']}, {row['condition']} at {command_text(row['command'])}: {row['diverged']}"
        for y in found
        for row in y["rows"]
        if row["diverged"]
    ]
    if diverged:
        lines += ["Robots whose simulation diverged (reset, not counted as falls, not measured): "
                  + "; ".join(diverged) + ".", ""]  # fmt: skip
    return lines


def robust_section(r: dict, out: Path) -> list[str]:
    """The robustness tables (``eval robust``): each condition and command, spine and rigid side by
    side, for the gallop policies and the turn policies; nothing when neither ran."""
    speed = {"gallop": "v_x (m/s)", "turn": "v_x / ω_z"}
    lines: list[str] = []
    for run in EXPERIMENTS["robust"].runs:  # robust: the gallop policies; robust-turn: the turn ones
        lines += _robust_tables(r, run.key, run.task, speed[run.task])
    if not lines:
        return []
    return [
        "## Robustness: latency, slippery floors, a command step, bumps",
        "",
        "Not the paper's experiment: action latency of 20 and 40 ms, floor friction 0.4 and 0.2 (the "
        f"model's own is {spec.FRICTION}), a command step, and ground bumps 0-4 cm high.",
        "",
        *lines,
    ]


def _head(r: dict) -> list[str]:
    """The title, the policies used and the targets table."""
    lines = ["# scheetah: the paper's experiments", ""]
    lines += ["Measured by `scheetah eval all`; the paper's numbers from its MuJoCo and Isaac Sim runs.", ""]
    used = sorted({str(x["policy"]) for x in r.values() if x and "policy" in x})
    if used:
        lines += ["Policies: " + ", ".join(f"`{u}`" for u in used) + ".", ""]
    rows = targets(r)
    if any(status != "no policy" for *_, status in rows):
        lines += [
            "## Targets of the spine policies",
            "",
            '"Must reach" is the paper\'s MuJoCo result, "aim" its Isaac result (issue 6).',
            "",
            "| target | here | must reach | aim | status |",
            "| --- | --- | --- | --- | --- |",
        ]
        lines += [f"| {' | '.join(cells)} |" for cells in rows] + [""]
    return lines


def _bullet_section(r: dict) -> list[str]:
    bullet = {k: v for k, v in r.items() if k.endswith("-bullet")}
    if not bullet:
        return []
    lines = [
        "## Second engine: the same exported policies in PyBullet",
        "",
        "| experiment | robot | MuJoCo | PyBullet |",
        "| --- | --- | --- | --- |",
    ]
    for key, x in bullet.items():
        experiment, robot, _ = key.split("-")
        m = r.get(f"{experiment}-{robot}")
        for f in EXPERIMENTS[experiment].compared:
            lines.append(f"| {experiment} {f} | {robot} | {_num(m and m[f])} | {_num(x and x[f])} |")
    return lines + [""]


def render(results: dict, out: Path) -> str:
    """report.md: per experiment, spine vs rigid vs the paper's MuJoCo and Isaac numbers, plots inline."""
    lines = _head(results)
    for experiment in EXPERIMENTS.values():
        if experiment.section:
            lines += globals()[experiment.section](results, out)
    lines += _bullet_section(results) + ["## Raw results", ""]
    for key, x in results.items():
        lines.append(f"- `{key}`: " + (f"[results.json]({key}/results.json)" if x else "no policy shipped"))
    return "\n".join(lines) + "\n"
