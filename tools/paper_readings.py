"""Readings of the paper's Q evaluated on the same grasps (``docs/paper_reproduction.md``).

    python tools/paper_readings.py runs/best_known [more run or study directories ...]

The paper writes Q = rho - 1000 [1/n_c(H)] (its eq. 1) and reports 11.08 -> 26.38 (parallelepiped)
and 13.036 -> 21.85 (duck), without saying how rho is normalised. For every initial and final
grasp of the runs found under the directories (``result.json`` files), this prints each reading's
values: the epsilon norm (L1: the contact normal forces sum to at most 1; Linf: each is at most
1), the torque scale (the object's max radius, 1 m, 1 mm: torques in newton-millimetres), the
torque reference point (the COM, or the bounding box's centre), and the sign and weight of the
n_c term; and whether the paper's initial and final values fall inside the range our grasps reach.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from pinograsp.objects import load_object  # noqa: E402
from pinograsp.paper_readings import PAPER_VALUES as PAPER  # noqa: E402
from pinograsp.quality import ferrari_canny  # noqa: E402
from pinograsp.record import RunRecordError, read_run_record  # noqa: E402


def readings(obj) -> dict:
    """name -> f(points, normals, n_c) for one object."""
    r_max = obj.torque_scale
    centre = obj.mesh.bounds.mean(axis=0)

    def eps(p, n, scale, norm="L1", edges=8, shift=None):
        q = p if shift is None else p - shift
        return ferrari_canny(q, n, 0.4, edges, scale, norm=norm)

    return {
        "literal: eps_L1(L = r_max) - 1000/n_c (the `paper` kind)":
            lambda p, n, nc: eps(p, n, r_max) - 1000 / nc,
        "literal, torques in N mm: eps_L1(L = 1 mm) - 1000/n_c":
            lambda p, n, nc: eps(p, n, 1e-3) - 1000 / nc,
        "1000 eps_L1(L = 1 m) - 1/n_c (`paper_rescaled`)":
            lambda p, n, nc: 1000 * eps(p, n, 1.0) - 1 / nc,
        "1000 eps_L1(L = 1 m) - 1/n_c, torques about the box centre":
            lambda p, n, nc: 1000 * eps(p, n, 1.0, shift=centre) - 1 / nc,
        "1000 eps_L1(L = r_max) - 1/n_c":
            lambda p, n, nc: 1000 * eps(p, n, r_max) - 1 / nc,
        "1000 eps_Linf(L = 1 m, 4 edges) - 1/n_c (unit normal forces)":
            lambda p, n, nc: 1000 * eps(p, n, 1.0, "Linf", 4) - 1 / nc,
        "1000 eps_Linf(L = 1 m, 8 edges) - 1/n_c (unit normal forces; what a `paper` run prints)":
            lambda p, n, nc: 1000 * eps(p, n, 1.0, "Linf", 8) - 1 / nc,
        "eps_L1(L = r_max) + 1000/n_c (the n_c term's sign flipped)":
            lambda p, n, nc: eps(p, n, r_max) + 1000 / nc,
    }


def grasps(directories: list[Path]):
    """(object name, 'initial'/'final', points, normals, n_c) of every feasible grasp found."""
    for directory in directories:
        for path in sorted(directory.rglob("result.json")):
            try:
                record = read_run_record(path)
            except RunRecordError:
                continue
            for which in ("initial", "final"):
                g = getattr(record, which)
                if g is not None and g.feasible:
                    yield record.object.name, which, g.points, g.normals, g.condition


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("directories", type=Path, nargs="+")
    args = parser.parse_args()
    values: dict = {}
    objects = {}
    for name, which, p, n, nc in grasps(args.directories):
        if name not in objects:
            objects[name] = (load_object(name), readings(load_object(name)))
        for reading, f in objects[name][1].items():
            v = f(p, n, nc) if math.isfinite(nc) else float("nan")
            values.setdefault((name, reading), {}).setdefault(which, []).append(v)
    for name in sorted(objects):
        paper = PAPER.get(name)
        count = len(next(iter(values[name, r] for r in objects[name][1]))["final"])
        print(f"\n{name}: {count} final grasps; paper: {paper[0]} -> {paper[1]}" if paper else name)
        print("| reading | initial Q: median [min, max] | final Q: median [min, max] | paper's "
              "initial in our initial range | paper's final in our final range |")
        print("|---|---|---|---|---|")
        for reading in objects[name][1]:
            row = values[name, reading]
            cells, inside = [], []
            for k, which in enumerate(("initial", "final")):
                v = np.array(row.get(which, []), float)
                v = v[np.isfinite(v)]
                if not len(v):
                    cells.append("n/a")
                    inside.append("n/a")
                    continue
                cells.append(f"{np.median(v):.4g} [{v.min():.4g}, {v.max():.4g}]")
                inside.append("yes" if paper and v.min() <= paper[k] <= v.max() else "no")
            print(f"| {reading} | {cells[0]} | {cells[1]} | {inside[0]} | {inside[1]} |")


if __name__ == "__main__":
    main()
