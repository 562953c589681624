"""Print what the IPOPT stage did in a study's hybrid runs (the numbers of
docs/study_pso_vs_hybrid.md).

    python tools/study_refinement_stats.py runs/study_pso_vs_hybrid

For every (object, method) with refinements: the runs, the distinct starts refined, how many
refinements improved their start, the median relative gain of those, and the refinements' wall
time; then the paired comparison of each hybrid with its global stage alone (same seed).
"""

from __future__ import annotations

import argparse
import csv
from pathlib import Path

import numpy as np

from pinograsp.record import read_run_record


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("study_dir", type=Path)
    args = parser.parse_args()
    groups: dict[tuple[str, str], list[dict]] = {}
    memetic: dict[str, list[dict]] = {}
    for path in sorted((args.study_dir / "runs").glob("*/result.json")):
        record = read_run_record(path)
        info = record.optimizer_info or {}
        if record.status != "completed":
            continue
        if "local_searches" in info:
            memetic.setdefault(record.object.name, []).append(info)
        if info.get("refinements") is not None:
            groups.setdefault((record.object.name, record.method), []).append(record)
    for obj, infos in sorted(memetic.items()):
        n = [i["local_searches"] for i in infos]
        ok = [i["successful_local_searches"] for i in infos]
        print(
            f"{obj} / memetic: {len(infos)} runs, {np.mean(n):.1f} refinements of the leader a "
            f"run, {sum(ok)} of {sum(n)} improved it"
        )
    for (obj, method), records in sorted(groups.items()):
        refs = [r for record in records for r in record.optimizer_info["refinements"]]
        improved = [r for r in refs if r["final_quality"] > r["start_quality"]]
        gains = [r["final_quality"] / r["start_quality"] - 1 for r in improved]
        times = [r["wall_time_s"] for r in refs]
        print(
            f"{obj} / {method}: {len(records)} runs, {len(refs)} refinements "
            f"({len(refs) / len(records):.1f} distinct starts a run), {len(improved)} improved "
            f"(median gain of those {np.median(gains) if gains else 0:.1%}), "
            f"wall time median {np.median(times):.2f} s, max {max(times):.2f} s"
        )
    if not (args.study_dir / "runs.csv").is_file():
        return  # the study has not finished yet
    with (args.study_dir / "runs.csv").open() as fh:
        rows = [r for r in csv.DictReader(fh) if r.get("status", "completed") == "completed"]
    q = {(r["object"], r["method"], r["seed"]): float(r["final_quality"]) for r in rows}
    for hybrid, base in (("hybrid", "pso"), ("pswarm_hybrid", "pswarm"), ("memetic", "pso")):
        for obj in sorted({r["object"] for r in rows}):
            pairs = [
                (q[(obj, hybrid, s)], q[(obj, base, s)])
                for (o, m, s) in q
                if o == obj and m == hybrid and (obj, base, s) in q
            ]
            if pairs:
                d = np.array([a - b for a, b in pairs])
                print(
                    f"{obj}: {hybrid} - {base}: better on {int((d > 0).sum())} of {len(d)} seeds, "
                    f"median {np.median(d):+.4f}"
                )


if __name__ == "__main__":
    main()
