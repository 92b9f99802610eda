"""The robot: its one spec (:mod:`.spec`) and the models built from it (:mod:`.build`)."""

from scheetah.robot.build import load_model, robot_mjcf, robot_urdf, scene_mjcf
from scheetah.robot.spec import VARIANTS, joint_names

__all__ = ["VARIANTS", "joint_names", "load_model", "robot_mjcf", "robot_urdf", "scene_mjcf"]
