"""TensorBoard curves of a run as one PNG (reward terms, curriculum, losses) and as JSON."""

from __future__ import annotations

import json
from pathlib import Path


def read_scalars(run_dir: Path) -> dict[str, list[tuple[int, float]]]:
    """Every scalar of every event file in ``run_dir``: tag -> [(step, value)], sorted by step."""
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    series: dict[str, dict[int, float]] = {}
    for events in sorted(run_dir.glob("events.out.tfevents.*")):
        acc = EventAccumulator(str(events), size_guidance={"scalars": 0})
        acc.Reload()
        for tag in acc.Tags()["scalars"]:
            for e in acc.Scalars(tag):
                series.setdefault(tag, {})[e.step] = e.value  # a resumed run overwrites its repeats
    return {tag: sorted(v.items()) for tag, v in series.items()}


def plot(run_dir: Path, out: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    scalars = read_scalars(run_dir)
    if not scalars:
        raise ValueError(f"no TensorBoard scalars in {run_dir}")
    panels = [
        ("Episode rewards (per second)", [t for t in scalars if t.startswith("Episode_Reward/")]),
        ("Curriculum", [t for t in scalars if t.startswith("Curriculum/max")]),
        ("Terminations per iteration", [t for t in scalars if t.startswith("Episode_Termination/")]),
        (
            "Training",
            [
                t
                for t in scalars
                if t in ("Train/mean_reward", "Train/mean_episode_length", "Policy/mean_std")
            ],
        ),
    ]
    panels = [(title, tags) for title, tags in panels if tags]
    fig, axes = plt.subplots(len(panels), 1, figsize=(10, 3.2 * len(panels)), sharex=True)
    axes = [axes] if len(panels) == 1 else axes
    for ax, (title, tags) in zip(axes, panels, strict=True):
        for tag in sorted(tags):
            steps, values = zip(*scalars[tag], strict=True)
            ax.plot(steps, values, label=tag.split("/")[-1], lw=1.2)
        ax.set_title(title)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, ncol=3, loc="best")
    axes[-1].set_xlabel("iteration")
    fig.suptitle(run_dir.name)
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def write_json(run_dir: Path, out: Path) -> Path:
    out.write_text(json.dumps(read_scalars(run_dir)))
    return out
