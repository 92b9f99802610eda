"""The committed model folders (Menagerie layout), written from the spec and checked by a test."""

from __future__ import annotations

from pathlib import Path

from scheetah.robot.build import robot_mjcf, robot_urdf, scene_mjcf
from scheetah.robot.spec import VARIANTS


def model_files() -> dict[str, str]:
    """Relative path -> text of every generated model file."""
    files: dict[str, str] = {}
    for variant in VARIANTS:
        folder = f"scheetah_{variant}"
        files[f"{folder}/scheetah_{variant}.xml"] = robot_mjcf(variant)
        files[f"{folder}/scene.xml"] = scene_mjcf(variant, include=f"scheetah_{variant}.xml")
        files[f"{folder}/scheetah_{variant}.urdf"] = robot_urdf(variant)
    return files


def write_model_files(root: Path) -> list[Path]:
    """Write every model file under ``root``; return the paths written."""
    written = []
    for rel, text in model_files().items():
        path = root / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
        written.append(path)
    return written
