"""``scheetah eval all``: every experiment on the shipped policies, and ``report.md``.

The policy of each experiment: top speed with ``gallop``, turning and the figure-8 with ``turn``,
self-righting with ``righting``; for each robot ``policies/<task>-<robot>/``. A missing policy is
reported as such, not guessed.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

from scheetah import checks as C
from scheetah.robot import spec

PAPER = {
    "speed": {"spine": {"isaac": 6.9, "mujoco": 6.0}, "rigid": {"isaac": 6.0, "mujoco": 4.8}},
    "turn": {
        "spine": {"in_place": {"isaac": 7.2, "mujoco": 5.3}, "moving": {"isaac": 7.8, "mujoco": 6.6}},
        "rigid": {"in_place": {"isaac": 6.2, "mujoco": 3.3}, "moving": {"isaac": 6.35, "mujoco": 3.6}},
    },
    "figure8": {  # MuJoCo only: (time s, path error m, velocity error m/s)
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
    },
    "righting": {  # success fractions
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
    },
}
"""The paper's numbers (``docs/paper.md``); Isaac ">98 %" and "<1 %" as 0.98, 0.01."""

TASK_OF = {"speed": "gallop", "turn": "turn", "figure8": "turn", "righting": "righting", "robust": "gallop",
           "robust-turn": "turn"}  # fmt: skip
PLOTS = {
    "speed": ["speed.png", "gait.png"],
    "turn": ["turn.png"],
    "figure8": ["figure8.png"],
    "righting": ["righting.png"],
}
MUJOCO_ONLY = ("figure8", "robust", "robust-turn")
"""Experiments PyBullet does not run (their configs have no engine)."""


@dataclass
class AllConfig(C.Checked):
    """Every experiment on every shipped policy."""

    RULES = {
        "robot": C.one_of("", *spec.VARIANTS),
        "trials": C.non_negative,
        "experiments": C.listed(str, choices=tuple(TASK_OF)),
        "engines": C.listed(str, choices=("mujoco", "bullet")),
    }

    policies: str = "policies"
    """Folder holding <task>-<robot>/ policy folders."""
    policy: str = ""
    """One policy folder or run directory to run every experiment on, in place of the shipped ones
    (it fills its robot's column of the report)."""
    robot: str = ""
    """Only this robot variant, spine or rigid; empty: both."""
    out: str = "out/eval"
    """Folder for <experiment>-<robot>/results.json, the plots and report.md."""
    trials: int = 0
    """Trials per experiment; 0 uses each experiment's quick default (speed/turn 8, figure-8 8,
    righting 100, robust 4 per condition and command). The figure-8 takes 8 laps, not 2, because
    one policy's 2 m/s path error ranged 0.04-0.11 m between sets of 2-4 laps."""
    experiments: str = "speed,turn,figure8,righting,robust,robust-turn"
    """Which experiments, comma-separated (robust: the gallop policies under latency, slippery floors
    and a command step; robust-turn: the same on the turn policies)."""
    engines: str = "mujoco"
    """Engines, comma-separated: mujoco, bullet (PyBullet runs speed, turn and righting)."""


OUTPUTS = ("report.md", "righting-compare.png")
"""What ``eval all`` writes into its out folder itself, besides each experiment's folder."""


def run_all(cfg: AllConfig, progress=print, bar: bool = False) -> Path:
    """Every experiment of ``cfg``; ``progress`` gets one line per case, ``bar`` draws progress bars."""
    from scheetah.eval import figure8, out_folder, righting, robust, speed, turn
    from scheetah.eval.progress import Bar

    makers = {
        "speed": (speed.SpeedConfig, speed.evaluate, 8, speed.OUTPUTS),
        "turn": (turn.TurnConfig, turn.evaluate, 8, turn.OUTPUTS),
        "figure8": (figure8.Figure8Config, figure8.evaluate, 8, figure8.OUTPUTS),
        "righting": (righting.RightingConfig, righting.evaluate, 100, righting.OUTPUTS),
        # 4, not robust's own 8: 11 short batches per policy keep `eval all` quick
        "robust": (robust.RobustConfig, robust.evaluate, 4, robust.OUTPUTS),
        "robust-turn": (robust.RobustConfig, robust.evaluate, 4, robust.OUTPUTS),
    }
    from scheetah.policy import Policy, PolicyError

    out = Path(cfg.out)
    results: dict = {}
    todo: list[tuple] = []
    if cfg.robot not in ("", "spine", "rigid"):
        raise PolicyError(f"--robot {cfg.robot!r}: choose spine or rigid")
    robots = [cfg.robot] if cfg.robot else ["spine", "rigid"]
    if cfg.policy:
        robots = [Policy(Path(cfg.policy), robot=cfg.robot or None).robot]
    engines = [e.strip() for e in cfg.engines.split(",") if e.strip()]
    for engine in engines:
        if engine not in ("mujoco", "bullet"):
            raise ValueError(f"unknown engine {engine!r}: choose mujoco or bullet")
    for experiment in [e.strip() for e in cfg.experiments.split(",") if e.strip()]:
        if experiment not in makers:
            raise ValueError(f"unknown experiment {experiment!r}: choose from {', '.join(makers)}")
        config_cls, evaluate, trials, outputs = makers[experiment]
        if experiment == "robust-turn" and cfg.policy:
            continue  # one --policy: robust already picks its commands by the policy's task
        for engine in engines:
            if engine == "bullet" and experiment in MUJOCO_ONLY:
                continue  # the paper's figure-8 is MuJoCo only, and so are the robustness runs
            for robot in robots:
                folder = Path(cfg.policy or Path(cfg.policies) / f"{TASK_OF[experiment]}-{robot}")
                key = f"{experiment}-{robot}" + ("-bullet" if engine == "bullet" else "")
                results[key] = None  # the report lists the experiments in this order
                if not cfg.policy and not any((folder / n).exists() for n in ("policy.json", "policy.onnx")):
                    progress(f"{key}: no policy at {folder}")
                    continue
                extra = {"engine": engine} if experiment not in MUJOCO_ONLY else {}
                run_cfg = config_cls(
                    policy=str(folder), trials=cfg.trials or trials, out=str(out / key), **extra
                )
                todo.append((key, folder, evaluate, run_cfg, outputs))
    # every folder written and every policy read is checked before the first experiment: one found
    # bad after an hour of the others would cost them
    out = out_folder(out, OUTPUTS)
    for _key, _folder, _, run_cfg, outputs in todo:
        out_folder(run_cfg.out, outputs)
    for folder in dict.fromkeys(folder for _, folder, *_ in todo):
        Policy(folder)
    for key, folder, evaluate, run_cfg, _ in todo:
        progress(f"{key}: {folder}")
        log = Bar(log=lambda msg, k=key: progress(f"  {k}: {msg}"), enabled=bar)
        results[key] = evaluate(run_cfg, progress=log)
    path = out / "report.md"
    compare_righting(out)
    path.write_text(render(results, out))
    return path


def targets(r: dict) -> list[tuple[str, str, str, str, str]]:
    """The spine policies against the project's targets: (target, here, must reach, aim, status),
    status one of "aim reached", "reached", "not reached", "no policy". "Must reach" is the paper's
    MuJoCo result, "aim" its Isaac result; the pitch aim (the paper's [-0.6, 0.3] rad) counts as met
    within 0.15 rad at each end. Pitch flexion is the negative side of the spine's pitch range."""
    rows = []

    def row(name: str, here: str | None, must: str, aim: str, ok_must: bool, ok_aim: bool) -> None:
        if here is None:
            status = "no policy"
        else:
            status = "aim reached" if ok_aim else "reached" if ok_must else "not reached"
        rows.append((name, here or "—", must, aim, status))

    sp, sr = r.get("speed-spine"), r.get("speed-rigid")
    if sp:
        top, g2 = sp["top_speed"], sp["gait"] == "rotary gallop (G2)"
        here = f"{top:.2f}, {sp['gait']}"
        row(
            "top speed, spine (m/s)",
            here,
            "≥ 6.0, rotary gallop (G2)",
            "≥ 6.9",
            top >= 6.0 and g2,
            top >= 6.9 and g2,
        )
    else:
        row("top speed, spine (m/s)", None, "≥ 6.0, rotary gallop (G2)", "≥ 6.9", False, False)
    gain = sp["top_speed"] / sr["top_speed"] - 1.0 if sp and sr and sr["top_speed"] > 0 else None
    here = None if gain is None else f"{gain:+.0%}"
    ok = gain is not None
    row(
        "top speed gain, spine over rigid",
        here,
        "≥ +15 %",
        "≥ +25 %",
        ok and gain >= 0.15,
        ok and gain >= 0.25,
    )
    tu = r.get("turn-spine")
    for key, name, must, aim in (
        ("in_place", "in-place turn", 5.3, 7.2),
        ("moving", "turn at 1 m/s", 6.6, 7.8),
    ):
        v = tu[key] if tu else None
        here = None if v is None else f"{v:.2f}"
        ok = v is not None
        row(f"{name}, spine (rad/s)", here, f"≥ {must}", f"≥ {aim}", ok and v >= must, ok and v >= aim)
    f8 = r.get("figure8-spine")
    lap = (f8 or {}).get("2.0")
    done = bool(lap) and lap["time"] is not None
    here = None if not f8 else f"{lap['time']:.2f} s, {lap['path_error']:.3f} m" if done else "no lap"
    must_ok = done and lap["time"] <= 9.2 and lap["path_error"] <= 0.044
    aim_ok = done and lap["time"] <= 8.5 and lap["path_error"] <= 0.034
    row("figure-8 at 2.0 m/s, spine", here, "≤ 9.2 s, ≤ 0.044 m", "≤ 8.5 s, ≤ 0.034 m", must_ok, aim_ok)
    rg = r.get("righting-spine")
    cases, must = ("pitch90", "roll135_pitch45", "roll180"), (0.96, 0.90, 0.88)
    here = rg and " / ".join(f"{rg[c]:.0%}" for c in cases)
    must_ok = bool(rg) and all(rg[c] >= m for c, m in zip(cases, must, strict=True))
    aim_ok = bool(rg) and all(rg[c] >= 0.98 for c in cases)
    row("righting, spine (90° / 135°+45° / 180°)", here, "≥ 96 / 90 / 88 %", "≥ 98 % each", must_ok, aim_ok)
    pitch = sp.get("pitch_range") if sp else None
    if pitch:
        flex, ext = -pitch[0], pitch[1]
        here = f"[{pitch[0]:.2f}, {pitch[1]:.2f}]"
        must_ok = flex > 0 and flex >= 1.5 * max(ext, 0.0)
        aim_ok = abs(pitch[0] + 0.6) <= 0.15 and abs(pitch[1] - 0.3) <= 0.15
    else:
        here, must_ok, aim_ok = None, False, False
    row("pitch spine range while galloping (rad)", here, "flexion ≥ 1.5 × extension", "about [-0.6, 0.3]",
        must_ok, aim_ok)  # fmt: skip
    return rows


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


def _num(v, fmt="{:.2f}") -> str:
    return "—" if v is None else fmt.format(v)


def render(results: dict, out: Path) -> str:
    """report.md: per experiment, spine vs rigid vs the paper's MuJoCo and Isaac numbers, plots inline."""
    lines = ["# scheetah: the paper's experiments", ""]
    lines += ["Measured by `scheetah eval all`; the paper's numbers from its MuJoCo and Isaac Sim runs.", ""]
    used = sorted({str(x["policy"]) for x in results.values() if x and "policy" in x})
    if used:
        lines += ["Policies: " + ", ".join(f"`{u}`" for u in used) + ".", ""]
    r = results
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
    if "speed-spine" in r or "speed-rigid" in r:
        lines += [
            "## Top speed (m/s)",
            "",
            "| | here | paper, MuJoCo | paper, Isaac | gait here | stride here | pitch range here (rad) "
            "| busiest motor here |",
            "| --- | --- | --- | --- | --- | --- | --- | --- |",
        ]
        for robot in ("spine", "rigid"):
            x = r.get(f"speed-{robot}")
            p = PAPER["speed"][robot]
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
        for robot in ("spine", "rigid"):
            rows = [t for t in (r.get(f"speed-{robot}") or {}).get("targets", []) if t.get("stride_hz")]
            if rows:
                cells = ", ".join(f"{t['target']:.1f} → {t['stride_hz']:.1f}" for t in rows)
                lines.append(f"- Stride frequency of {robot} by target (m/s → Hz): {cells}.")
        lines += [""] + _plots(out, "speed", r)
    if "turn-spine" in r or "turn-rigid" in r:
        lines += [
            "## Turning: highest held yaw rate (rad/s)",
            "",
            "| | in place | paper MuJoCo / Isaac | at 1 m/s | paper MuJoCo / Isaac |",
            "| --- | --- | --- | --- | --- |",
        ]
        for robot in ("spine", "rigid"):
            x = r.get(f"turn-{robot}")
            p = PAPER["turn"][robot]
            pi, pm = p["in_place"], p["moving"]
            lines.append(
                f"| {robot} | {_num(x and x['in_place'])} | {pi['mujoco']} / {pi['isaac']} | "
                f"{_num(x and x['moving'])} | {pm['mujoco']} / {pm['isaac']} |"
            )
        for robot in ("spine", "rigid"):
            push = _sideways(r.get(f"turn-{robot}"))
            if push:
                lines.append(
                    f"- {robot} at 1 m/s, the fastest held turn: forward {push[0]:.2f} m/s, centripetal "
                    f"acceleration {push[1]:.2f} m/s² (the paper's 6.6 rad/s at 1 m/s needs 6.6)."
                )
            com = _com_line(robot, r.get(f"turn-{robot}"))
            if com:
                lines.append(com)
        tolerances = {
            (r.get(f"turn-{robot}") or {}).get("config", {}).get("forward_tolerance")
            for robot in ("spine", "rigid")
        }
        tolerances.discard(None)
        if len(tolerances) == 1 and (tol := tolerances.pop()) >= 0:
            lines.append(
                f"- At 1 m/s a target is held only with the mean forward speed within {100 * tol:.0f} % "
                'of the command (the paper turns "while tracking v_x = 1 m/s").'
            )
        lines += [""] + _plots(out, "turn", r)
    if "figure8-spine" in r or "figure8-rigid" in r:
        lines += [
            "## Figure-8 (time s / path error m / velocity error m/s)",
            "",
            "| v_x | spine here | spine paper | rigid here | rigid paper |",
            "| --- | --- | --- | --- | --- |",
        ]
        speeds = ("1.0", "1.5", "2.0", "2.5")
        for vx in speeds:
            cells = []
            for robot in ("spine", "rigid"):
                x = (r.get(f"figure8-{robot}") or {}).get(vx)
                here = " / ".join(
                    [
                        _num(x and x["time"]),
                        _num(x and x["path_error"], "{:.3f}"),
                        _num(x and x["velocity_error"], "{:.3f}"),
                    ]
                )
                p = PAPER["figure8"][robot][vx]
                cells += [here, f"{p[0]} / {p[1]} / {p[2]}"]
            lines.append(f"| {vx} | " + " | ".join(cells) + " |")
        notes = []
        for robot in ("spine", "rigid"):
            x = (r.get(f"figure8-{robot}") or {}).get("2.0")
            if x and x.get("path_error_worst") is not None:
                notes.append(
                    f"{robot} {x['completed']} of {x['trials']} laps, worst {x['path_error_worst']:.3f} m"
                )
        from scheetah.eval.figure8 import RAMP_ACCEL, exact_lap_time

        exact = " / ".join(f"{exact_lap_time(float(v)):.2f}" for v in speeds)
        lines += [
            "",
            "Time: the median lap; errors: the mean over the laps"
            + (". At 2.0 m/s: " + "; ".join(notes) if notes else "")
            + f". From the stand, the command ramping at {RAMP_ACCEL:g} m/s², a robot that ran exactly"
            f" v_x would take {exact} s: a faster lap runs faster than commanded.",
        ]
        lines += [""] + _plots(out, "figure8", r)
    if "righting-spine" in r or "righting-rigid" in r:
        lines += [
            "## Aerial self-righting from 2 m (success)",
            "",
            "| orientation | spine here | spine paper MuJoCo / Isaac | rigid here "
            "| rigid paper MuJoCo / Isaac |",
            "| --- | --- | --- | --- | --- |",
        ]
        for case, label in (
            ("pitch90", "pitch 90°"),
            ("roll135_pitch45", "roll 135°, pitch 45°"),
            ("roll180", "roll 180°"),
        ):
            cells = []
            for robot in ("spine", "rigid"):
                x = r.get(f"righting-{robot}")
                p = PAPER["righting"][robot][case]
                cells += [_num(x and x[case], "{:.0%}"), f"{p['mujoco']:.0%} / {p['isaac']:.0%}"]
            lines.append(f"| {label} | " + " | ".join(cells) + " |")
        lines += [""] + _plots(out, "righting", r)
    lines += _robust_section(r)
    bullet = {k: v for k, v in r.items() if k.endswith("-bullet")}
    if bullet:
        lines += [
            "## Second engine: the same exported policies in PyBullet",
            "",
            "| experiment | robot | MuJoCo | PyBullet |",
            "| --- | --- | --- | --- |",
        ]
        fields = {
            "speed": ("top_speed",),
            "turn": ("in_place", "moving"),
            "righting": ("pitch90", "roll135_pitch45", "roll180"),
        }
        for key, x in bullet.items():
            experiment, robot, _ = key.split("-")
            m = r.get(f"{experiment}-{robot}")
            for f in fields[experiment]:
                lines.append(f"| {experiment} {f} | {robot} | {_num(m and m[f])} | {_num(x and x[f])} |")
        lines.append("")
    lines += ["## Raw results", ""]
    for key, x in r.items():
        lines.append(f"- `{key}`: " + (f"[results.json]({key}/results.json)" if x else "no policy shipped"))
    return "\n".join(lines) + "\n"


def _robust_section(r: dict) -> list[str]:
    """The robustness tables (``eval robust``): each condition and command, spine and rigid side by
    side, for the gallop policies and the turn policies; nothing when neither ran."""
    from scheetah.eval.robust import command_text, report_rows

    lines: list[str] = []
    for prefix, task, speed in (("robust", "gallop", "v_x (m/s)"), ("robust-turn", "turn", "v_x / ω_z")):
        found = [x for x in (r.get(f"{prefix}-spine"), r.get(f"{prefix}-rigid")) if x]
        if not found:
            continue
        x = found[0]
        trials = " / ".join(sorted({str(y["trials"]) for y in found}))
        lines += [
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


def compare_righting(out: Path) -> Path | None:
    """``righting-compare.png``: roll angle and roll rate of robot 0 in each drop, spine against rigid
    (the paper's Fig. 7), from the ``traces.npz`` that ``eval righting`` writes."""
    import numpy as np

    from scheetah.eval.righting import CASES

    found = {r: out / f"righting-{r}" / "traces.npz" for r in ("spine", "rigid")}
    found = {r: np.load(p) for r, p in found.items() if p.is_file()}
    if not found:
        return None
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, len(CASES), figsize=(4 * len(CASES), 5), sharex=True, squeeze=False)
    for col, case in enumerate(CASES):
        for robot, d in found.items():
            t = np.arange(1, len(d[f"{case}_roll_deg"]) + 1) * float(d["dt"])
            axes[0, col].plot(t, d[f"{case}_roll_deg"], label=robot)
            axes[1, col].plot(t, d[f"{case}_roll_rate"], label=robot)
        axes[0, col].set_title(case)
        axes[0, col].set_ylabel("roll (deg)")
        axes[1, col].set_ylabel("roll rate (rad/s)")
        axes[1, col].set_xlabel("time after release (s)")
        axes[0, col].legend(fontsize=8)
    for ax in axes.flat:
        ax.grid(alpha=0.3)
    fig.tight_layout()
    path = out / "righting-compare.png"
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def _plots(out: Path, experiment: str, results: dict) -> list[str]:
    lines = []
    if experiment == "righting" and (out / "righting-compare.png").exists():
        lines.append("![righting, spine against rigid](righting-compare.png)")
    for robot in ("spine", "rigid"):
        key = f"{experiment}-{robot}"
        if results.get(key):
            for name in PLOTS[experiment]:
                if (out / key / name).exists():
                    lines.append(f"![{key} {name}]({key}/{name})")
    return lines + [""] if lines else []


def load_results(out: Path) -> dict:
    """Results already written under ``out`` (for re-rendering the report)."""
    found = {}
    for d in sorted(out.iterdir()):
        f = d / "results.json"
        if f.is_file():
            found[d.name] = json.loads(f.read_text())
    return found
