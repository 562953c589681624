"""Output writers behind one interface (:class:`OutputWriter`): figures and grasp exports.

``output.figures`` turns :class:`FiguresWriter` on or off; ``output.export`` lists the export
writers (``json``: grasps.json, ``glb`` / ``obj``: the posed hand and object). A new format is a
module here with an :class:`OutputWriter` subclass and one entry in :data:`WRITERS`.
"""

from __future__ import annotations

from ..errors import UnknownNameError
from .base import OutputWriter, RunOutputs
from .figures import FiguresWriter
from .grasp_export import GlbWriter, GraspJsonWriter, ObjWriter, grasp_export, posed_scene

#: name -> writer class
WRITERS: dict[str, type[OutputWriter]] = {
    w.name: w for w in (FiguresWriter, GraspJsonWriter, GlbWriter, ObjWriter)
}


def get_writer(name: str) -> OutputWriter:
    if name not in WRITERS:
        raise UnknownNameError("output writer", name, WRITERS)
    return WRITERS[name]()


def writers_for(output_config) -> list[OutputWriter]:
    """The writers an ``output`` config section asks for, figures first."""
    names = (["figures"] if output_config.figures else []) + list(output_config.export)
    return [get_writer(n) for n in names]


__all__ = [
    "WRITERS",
    "FiguresWriter",
    "GlbWriter",
    "GraspJsonWriter",
    "ObjWriter",
    "OutputWriter",
    "RunOutputs",
    "get_writer",
    "grasp_export",
    "posed_scene",
    "writers_for",
]
