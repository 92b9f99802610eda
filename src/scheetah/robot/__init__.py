"""The robot: its one spec (:mod:`.spec`) and the models built from it (:mod:`.build`)."""

from scheetah.robot.spec import VARIANTS, joint_names

__all__ = ["VARIANTS", "joint_names", "load_model", "robot_mjcf", "robot_urdf", "scene_mjcf"]

_BUILT = ("load_model", "robot_mjcf", "robot_urdf", "scene_mjcf")


def __getattr__(name: str):
    """The model builders load on first use, so that the spec alone (``scheetah <cmd> --help``'s
    choices) does not import MuJoCo."""
    if name in _BUILT:
        from scheetah.robot import build

        return getattr(build, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
