"""The options of the small commands (``model``, ``export``, ``curves``, ``bench --json``) as
dataclasses, made into flags by :func:`scheetah.config.add_config_args` like every other command's."""

from __future__ import annotations

from dataclasses import dataclass, field

from scheetah import checks as C
from scheetah.robot.spec import VARIANTS

FORMATS = ("mjcf", "urdf")


@dataclass(frozen=True)
class ModelExportArgs(C.Checked):
    """``scheetah model export``."""

    RULES = {"robot": C.one_of(*VARIANTS), "format": C.one_of(*FORMATS)}

    robot: str = field(default="spine", metadata={"choices": VARIANTS})
    """robot variant"""
    format: str = field(default="mjcf", metadata={"choices": FORMATS})
    """file format"""
    out: str = field(default="", metadata={"required": True, "metavar": "OUT"})
    """file to write"""


@dataclass(frozen=True)
class ModelWriteArgs(C.Checked):
    """``scheetah model write``."""

    dir: str = "models"
    """where the model folders go"""


@dataclass(frozen=True)
class ModelInfoArgs(C.Checked):
    """``scheetah model info``."""

    RULES = {"robot": C.one_of(*VARIANTS)}

    robot: str = field(default="spine", metadata={"choices": VARIANTS})
    """robot variant"""


@dataclass(frozen=True)
class ExportArgs(C.Checked):
    """``scheetah export``."""

    run_dir: str = field(default="", metadata={"positional": True, "required": True})
    """a run directory of scheetah train"""
    checkpoint: str | None = None
    """the model_<it>.pt to export (default: the newest)"""
    out: str = field(default="", metadata={"required": True, "metavar": "OUT"})
    """the policy folder to write"""


@dataclass(frozen=True)
class CurvesArgs(C.Checked):
    """``scheetah curves``."""

    run_dir: tuple[str, ...] = field(default=(), metadata={"positional": True, "required": True})
    """a run directory of scheetah train; several: their curricula compared"""
    out: str | None = None
    """PNG to write (default: RUN_DIR/curves.png; with several runs curriculum.png)"""
