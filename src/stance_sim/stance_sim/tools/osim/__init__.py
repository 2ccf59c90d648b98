"""OpenSim (.osim) → MuJoCo (MJCF) converter for the stance model."""
from .convert import JOINT_NAMES, build, write

__all__ = ["JOINT_NAMES", "build", "write"]
