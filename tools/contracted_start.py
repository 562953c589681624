"""A start file for ``seed_grasp.method: given``: a grasp with its contacts pulled in, palm kept.

    python tools/contracted_start.py GRASP_FILE --pull 0.5 --out runs/contracted_start.json \
        [--config configs/default.yaml] [--set object.name=duck] [--grasp feasible]

Reads a grasp (a run's ``result.json`` or a best-known reference, as ``seed_grasp.start`` does),
moves every contact ``--pull`` of the way towards the contacts' centroid, in its own tangent
plane (the part along its normal kept), onto the surface point nearest 2 mm outside that, and
keeps the palm pose and the contacts' order. The grasp keeps its sides (which finger presses on
which side, ``pinograsp/contact_groups.py``) but loses the climb towards the edges, so a search
from it shows what the basin of those sides gives. Writes a start file (``schema_version``,
``final``: the grasp as a run record's final entry, with ``x`` and the contacts) that
``--set seed_grasp.method=given --set seed_grasp.start=FILE`` reads. This is the experiment of
``docs/best_known.md`` ("Starts in the reference's basin").
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np


def contracted(evaluator, x: np.ndarray, pull: float) -> np.ndarray:
    """The candidate (n,) ``x`` with its contacts pulled ``pull`` (0: none, 1: all the way) of
    the way towards their centroid, each in its own tangent plane, then onto the surface."""
    if not 0.0 <= pull <= 1.0:
        raise ValueError(f"--pull must lie in [0, 1], got {pull}")
    surface, _, _ = evaluator.decode(np.asarray(x, float)[None])
    p, n = surface.points, surface.normals
    d = p.mean(axis=0) - p
    d -= np.sum(d * n, axis=1, keepdims=True) * n  # in each contact's tangent plane
    near, _ = evaluator.object.closest_points(p + pull * d + 0.002 * n)
    out = np.array(x, float)
    out[: evaluator.n_fingers * evaluator.dim] = evaluator.chart.inverse(
        near.points, near.faces
    ).ravel()
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("grasp_file", type=Path)
    parser.add_argument("--pull", type=float, required=True)
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument("--config", type=Path, default=Path("configs/default.yaml"))
    parser.add_argument("--grasp", default=None, help="final / initial, or feasible / holds")
    parser.add_argument("--set", action="append", default=[], help="a configuration override")
    args = parser.parse_args(argv)

    from pinograsp.config import load_run_config
    from pinograsp.errors import PinograspError
    from pinograsp.experiments import grasp_record
    from pinograsp.files import write_json_atomic
    from pinograsp.setup import build_setup
    from pinograsp.start_grasp import start_vector

    try:
        config, base = load_run_config(args.config, args.set)
        setup = build_setup(config, base)
        x = start_vector(setup, args.grasp_file, args.grasp)
        moved = setup.evaluator.evaluate(contracted(setup.evaluator, x, args.pull))
        # a run record's final entry (the x and contacts seed_grasp.start reads, as result.json)
        write_json_atomic(args.out, {"schema_version": 2, "final": grasp_record(setup, moved)})
        q = moved.quality
    except (PinograspError, ValueError) as exc:
        print(f"contracted_start: error: {exc}", file=sys.stderr)
        return 2
    print(f"{args.out}: contacts pulled {args.pull:g} towards their centroid, Q {q:.6g}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
