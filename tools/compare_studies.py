"""Pair the runs of two studies that differ in one setting (prints a Markdown table).

    python tools/compare_studies.py A/runs.csv B/runs.csv [--label-a disc] [--label-b default]
        [--method-a cmaes_race --method-b cmaes]

Rows are paired by hand, object, method and seed (only pairs present in both, both completed);
with ``--method-a`` / ``--method-b`` the rows of those two methods are paired across the studies;
for each hand, object and method: the pairs, the median final Q of each side, the median of the
paired differences A − B, the Wilcoxon signed-rank p-value (scipy), and how many final grasps held
in all six directions of the simulated validation on each side.
"""

from __future__ import annotations

import argparse
import csv
from pathlib import Path

import numpy as np
from scipy.stats import wilcoxon


def read_rows(path: Path, method: str | None = None) -> dict[tuple, dict]:
    """Completed rows keyed by (hand, object, method, seed); only ``method``'s (keyed as
    "(paired)") when given."""
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return {
        (r["hand"], r["object"], "(paired)" if method else r["method"], int(r["seed"])): r
        for r in rows
        if r.get("status", "completed") == "completed" and r["final_quality"] not in ("", "nan")
        and (method is None or r["method"] == method)
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("a", type=Path)
    parser.add_argument("b", type=Path)
    parser.add_argument("--label-a", default="A")
    parser.add_argument("--label-b", default="B")
    parser.add_argument("--method-a", default=None)
    parser.add_argument("--method-b", default=None)
    args = parser.parse_args()
    if (args.method_a is None) != (args.method_b is None):
        parser.error("give both --method-a and --method-b, or neither")
    a, b = read_rows(args.a, args.method_a), read_rows(args.b, args.method_b)
    keys = sorted(set(a) & set(b))
    groups = sorted({k[:3] for k in keys})
    la, lb = args.label_a, args.label_b
    print(f"| hand | object | method | pairs | median Q {la} | median Q {lb} | median ({la} − {lb}) "
          f"| Wilcoxon p | holds {la} | holds {lb} |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for group in groups:
        pair = [k for k in keys if k[:3] == group]
        qa = np.array([float(a[k]["final_quality"]) for k in pair])
        qb = np.array([float(b[k]["final_quality"]) for k in pair])
        d = qa - qb
        p = "n/a" if len(d) < 2 or np.all(d == 0) else f"{wilcoxon(d).pvalue:.3g}"
        holds_a = sum(a[k].get("holds") == "True" for k in pair)
        holds_b = sum(b[k].get("holds") == "True" for k in pair)
        print(
            f"| {group[0]} | {group[1]} | {group[2]} | {len(pair)} | {np.median(qa):.4g} | "
            f"{np.median(qb):.4g} | {np.median(d):.4g} | {p} | {holds_a}/{len(pair)} | "
            f"{holds_b}/{len(pair)} |"
        )


if __name__ == "__main__":
    main()
