"""Exceptions raised by pinograsp.

Every error the library raises on bad input derives from :class:`PinograspError`, so a caller can
catch one type. Subclasses carry the data a user needs to fix the input (the valid names, the
frames that exist, the file that is missing).
"""

from __future__ import annotations

from collections.abc import Iterable


class PinograspError(Exception):
    """Base class of every pinograsp error."""


class UnknownNameError(PinograspError, KeyError):
    """A name (hand, object, chart, objective, optimiser) is not registered.

    Attributes:
        kind: what was looked up, e.g. ``"hand"``.
        name: the name asked for.
        available: the names that exist.
    """

    def __init__(self, kind: str, name: str, available: Iterable[str]):
        self.kind = kind
        self.name = name
        self.available = sorted(available)
        super().__init__(f"unknown {kind} {name!r}; available: {', '.join(self.available)}")

    def __str__(self) -> str:  # KeyError quotes its message otherwise
        return self.args[0]


class MissingFileError(PinograspError, FileNotFoundError):
    """A file the input refers to does not exist."""

    def __init__(self, what: str, path: object):
        self.path = str(path)
        super().__init__(f"{what} not found: {self.path}")


class FrameNotFoundError(PinograspError, ValueError):
    """A frame named in a hand's metadata is not in its URDF."""

    def __init__(self, frame: str, available: Iterable[str], source: str = "the model"):
        self.frame = frame
        self.available = sorted(available)
        super().__init__(
            f"frame {frame!r} not found in {source}; frames: {', '.join(self.available)}"
        )


class HandModelError(PinograspError, ValueError):
    """A hand description (URDF or metadata) cannot be used."""


class UnsupportedJointError(HandModelError):
    """A joint type that a kinematics back-end cannot transcribe."""

    def __init__(self, joint: str, joint_type: str, supported: Iterable[str], backend: str):
        self.joint = joint
        self.joint_type = joint_type
        self.supported = sorted(supported)
        super().__init__(
            f"joint {joint!r} has type {joint_type}, which the {backend} does not support; "
            f"supported: {', '.join(self.supported)}"
        )


class MeshError(PinograspError, ValueError):
    """A mesh cannot be used (not a surface, not closed, several bodies, ...)."""


class ChartError(PinograspError, ValueError):
    """A surface chart cannot be built on this mesh."""


class QualityInputError(PinograspError, ValueError):
    """Contacts passed to a quality metric are malformed (shape, NaN, ...)."""


class ConfigError(PinograspError, ValueError):
    """A run or study configuration is invalid."""


class InvalidInputError(PinograspError, ValueError):
    """An array or pose passed to a library function has the wrong shape or non-finite entries."""


class OutputDirError(PinograspError):
    """An output directory that cannot be used (a file, not writable, or holding another run)."""
