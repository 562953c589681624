"""The output-writer interface: a finished run's record in, files out (``docs/architecture.md``)."""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from pathlib import Path
from typing import ClassVar

from ..record import RunRecord


@dataclass
class RunOutputs:
    """What a writer may read: the run's setup (hand, object, evaluator, config), its validated
    record, its directory and (when the run just finished) its history."""

    setup: object  # pinograsp.setup.RunSetup
    record: RunRecord
    out_dir: Path
    history: list | None = None


class OutputWriter(ABC):
    """Writes some files of a finished run.

    Subclasses set :attr:`name` (the key in ``output.export`` or ``figures``) and implement
    :meth:`write`, returning the paths written. Writers never change ``result.json``.
    """

    name: ClassVar[str] = ""

    @abstractmethod
    def write(self, run: RunOutputs) -> list[Path]: ...
