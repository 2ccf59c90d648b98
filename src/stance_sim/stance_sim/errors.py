"""Exceptions raised by the stance packages (one base class, one subclass per failure kind).

:class:`UserInputError` is the one kind that means "the user gave a bad file, value or
parameter": entry points print it as one line and exit with code 2 (``ros_common.run_main``).
Every other exception is a fault of the program and keeps its traceback.
"""
from __future__ import annotations


class StanceError(Exception):
    """Base class of every error raised on purpose by the stance packages."""


class UserInputError(StanceError, ValueError):
    """Bad user input: a file, a value or a parameter; the message names the field or file.

    A ValueError too, so callers that catch ValueError (and tests with ``pytest.raises(ValueError)``)
    keep working."""


class ModelError(UserInputError):
    """A model file (.osim, MJCF or model card) is missing, malformed or inconsistent."""


class PresetError(UserInputError):
    """A controller preset is missing a field or holds an invalid value."""
