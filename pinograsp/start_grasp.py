"""A seed grasp read from a file: ``seed_grasp: {method: given, start: <path>}``.

The search starts from a grasp found before instead of searching for a seed: the final (or the
initial, or the k-th of its distinct grasps, ``output.grasps``) grasp of a run's ``result.json``, or the best feasible grasp (or the best that held) of a
best-known reference in ``pinograsp/data/best_known/``. The grasp's candidate vector ``x`` is used
as it is, so it must mean the same grasp here, which is checked:

- from a ``result.json``: ``x`` decoded by this run's chart must give the recorded fingertip
  contacts (points within :data:`POINT_TOLERANCE`, the same fingers in the same order): a
  different object, scale, chart or hand is caught whatever its name;
- from a best-known reference: its run's ``hand``, ``object`` and ``chart`` sections must equal
  this run's (the reference is re-scored from them by ``tests/test_best_known.py``);
- either way ``x`` must have this run's length and lie inside its search box (the palm's box
  depends on ``optimizer.palm_range``).

The start need not be feasible (the search climbs from it; the run records it as its initial
grasp, with its violations). It costs one exact evaluation.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from .errors import InvalidInputError, MissingFileError, UnknownNameError

#: [m] how far a recorded contact may lie from where ``x`` puts it (the records round-trip floats
#: exactly; this only absorbs the chart's arithmetic)
POINT_TOLERANCE = 1e-9

#: which grasps each kind of file holds, the first one the default
GRASPS = {"result": ("final", "initial"), "best_known": ("feasible", "holds")}


def read_start(path: Path, grasp: str | None = None) -> tuple[str, dict, dict]:
    """The file's kind (``result`` or ``best_known``), the chosen grasp entry and the whole file.

    Args:
        path: a run's ``result.json`` or a best-known reference file.
        grasp: ``final`` / ``initial`` or a rank ``1``, ``2``, ... of the run's distinct grasps
            (result, ``output.grasps``), ``feasible`` / ``holds`` (best known); None: ``final``
            / ``feasible``.

    Raises:
        MissingFileError: no such file.
        InvalidInputError: not JSON, not one of the two kinds, or the grasp has no ``x``.
        UnknownNameError: ``grasp`` is not one the file's kind holds.
    """
    path = Path(path)
    if not path.is_file():
        raise MissingFileError("seed_grasp.start", path)
    try:
        data = json.loads(path.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise InvalidInputError(f"seed_grasp.start {path} is not JSON: {exc}") from exc
    if isinstance(data, dict) and "final" in data and "schema_version" in data:
        kind = "result"
    elif isinstance(data, dict) and "feasible" in data and "scoring" in data:
        kind = "best_known"
    else:
        raise InvalidInputError(
            f"seed_grasp.start {path} is neither a run's result.json nor a best-known reference"
        )
    names = GRASPS[kind]
    grasp = names[0] if grasp is None else grasp
    if kind == "result" and str(grasp).isdigit():
        return kind, _ranked(data, int(grasp), path), data
    if grasp not in names:
        extra = ["1, 2, ... (the ranked grasps)"] if kind == "result" else []
        raise UnknownNameError(f"grasp of a {kind.replace('_', '-')} file", grasp, [*names, *extra])
    entry = data.get(grasp)
    if not isinstance(entry, dict) or "x" not in entry:
        raise InvalidInputError(
            f"seed_grasp.start {path} has no {grasp} grasp with its candidate vector x "
            f"(a run that failed before its search, or a record older than schema 2)"
        )
    return kind, entry, data


def _ranked(data: dict, rank: int, path: Path) -> dict:
    """The ``rank``-th (1: the best) of a result.json's distinct grasps (``output.grasps``)."""
    ranked = data.get("grasps") or []
    if not 1 <= rank <= len(ranked):
        raise InvalidInputError(
            f"seed_grasp.start {path} has {len(ranked)} ranked grasps (output.grasps), no grasp "
            f"{rank}" + ("; use final or initial" if not ranked else f"; ranks 1 to {len(ranked)}")
        )
    entry = ranked[rank - 1]
    if "x" not in entry:
        raise InvalidInputError(f"seed_grasp.start {path}: its grasp {rank} has no x")
    return entry


def start_vector(setup, path: Path, grasp: str | None = None) -> np.ndarray:
    """The candidate vector (n,) of the grasp in ``path``, checked against ``setup``.

    Args:
        setup: the run's :class:`~pinograsp.setup.RunSetup` (its evaluator, chart and config).
        path, grasp: see :func:`read_start`.

    Raises:
        InvalidInputError: the grasp is not this run's kind of grasp (another hand, object or
            chart), has the wrong length, or lies outside the search box.
    """
    kind, entry, data = read_start(path, grasp)
    ev = setup.evaluator
    x = np.asarray(entry["x"], dtype=float)
    if x.shape != ev.lower.shape or not np.all(np.isfinite(x)):
        raise InvalidInputError(
            f"seed_grasp.start {path}: its x has shape {x.shape}, this run's candidates "
            f"{ev.lower.shape} (another hand or chart)"
        )
    if kind == "result":
        _check_contacts(ev, x, entry, path)
    else:
        _check_sections(setup.config.model_dump(), entry.get("config") or {}, path)
    outside = np.flatnonzero((x < ev.lower) | (x > ev.upper))
    if len(outside):
        i = int(outside[0])
        raise InvalidInputError(
            f"seed_grasp.start {path}: coordinate {i} of x ({x[i]:.6g}) lies outside this run's "
            f"search box [{ev.lower[i]:.6g}, {ev.upper[i]:.6g}] ({len(outside)} coordinates "
            f"outside; the palm's box is optimizer.palm_range, docs/evaluation.md)"
        )
    return x


def _check_contacts(ev, x: np.ndarray, entry: dict, path: Path) -> None:
    """The recorded contacts must be where this run's chart puts ``x``'s."""
    fingers = [f.name for f in ev.hand.fingers]
    recorded = entry.get("contacts") or []
    names = [c.get("finger") for c in recorded]
    if names != fingers:
        raise InvalidInputError(
            f"seed_grasp.start {path}: its grasp has the fingers {names}, this run's hand "
            f"{ev.hand.name} has {fingers}"
        )
    surface, _, _ = ev.decode(x[None])
    points = np.array([c["point"] for c in recorded], dtype=float)
    off = np.linalg.norm(surface.points - points, axis=1)
    if off.max() > POINT_TOLERANCE:
        i = int(np.argmax(off))
        raise InvalidInputError(
            f"seed_grasp.start {path}: its x puts the {fingers[i]} contact {off[i]:.3g} m from "
            f"where the file records it: the grasp was found on another object, scale or chart "
            f"than this run's"
        )


def _check_sections(config: dict, theirs: dict, path: Path) -> None:
    """A best-known grasp's hand, object and chart sections must be this run's."""
    for section in ("hand", "object", "chart"):
        mine = json.loads(json.dumps(config.get(section)))
        if theirs.get(section) != mine:
            raise InvalidInputError(
                f"seed_grasp.start {path}: its grasp was found with {section} "
                f"{theirs.get(section)}, this run has {mine}"
            )
