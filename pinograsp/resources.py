"""Locating the files pinograsp ships: hand descriptions and built-in meshes.

``robots/`` lives at the repository root. A wheel carries it inside the package as
``pinograsp/_robots`` (see ``pyproject.toml``); an editable install or a source checkout reads it
from the repository root. Both are looked up here, so no caller needs to know which install it runs
from.
"""

from __future__ import annotations

from functools import cache
from pathlib import Path

from .errors import PinograspError

_PACKAGE_DIR = Path(__file__).resolve().parent


@cache
def robots_dir() -> Path:
    """Directory holding the shipped hand descriptions (one sub-directory per hand)."""
    for candidate in (_PACKAGE_DIR / "_robots", _PACKAGE_DIR.parent / "robots"):
        if candidate.is_dir():
            return candidate
    raise PinograspError(
        f"the hand descriptions shipped with pinograsp are missing (looked in "
        f"{_PACKAGE_DIR / '_robots'} and {_PACKAGE_DIR.parent / 'robots'}); reinstall the package"
    )


def objects_dir() -> Path:
    """Directory holding the built-in object meshes (package data)."""
    return _PACKAGE_DIR / "data" / "objects"


def best_known_dir() -> Path:
    """Directory holding the best-known reference grasps (package data, ``docs/best_known.md``)."""
    return _PACKAGE_DIR / "data" / "best_known"


@cache
def example_robot_data_dir() -> Path:
    """The ``share/example-robot-data`` directory of the installed ``example-robot-data`` package.

    Version 6 of the package ships the robot files but no Python module, so the directory is found
    through the distribution's file list.
    """
    from importlib import metadata

    try:
        dist = metadata.distribution("example-robot-data")
    except metadata.PackageNotFoundError as exc:
        raise PinograspError(
            "the Allegro hands need the 'example-robot-data' package: pip install example-robot-data"
        ) from exc
    for file in dist.files or ():
        parts = Path(str(file)).parts
        if "example-robot-data" in parts and "robots" in parts:
            root = Path(str(dist.locate_file(file))).resolve()
            while root.name != "example-robot-data":
                root = root.parent
            return root
    raise PinograspError("example-robot-data is installed but ships no robot files")
