"""Exceptions raised by the stance packages (one base class, one subclass per failure kind)."""
from __future__ import annotations


class StanceError(Exception):
    """Base class of every error raised on purpose by the stance packages."""


class ModelError(StanceError):
    """A model file (.osim, MJCF or model card) is missing, malformed or inconsistent."""


class PresetError(StanceError):
    """A controller preset is missing a field or holds an invalid value."""
