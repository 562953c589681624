"""Reproduce the paper's two case studies over several seeds and print the tables of
docs/paper_reproduction.md.

    python tools/paper_reproduction.py [--seeds 0 1 2 3 4] [--out runs/reproduction]

For each object (parallelepiped, duck) it runs three variants through the same code path as
``pinograsp run``: the paper configuration (disc chart, the literal ``paper`` objective), the same
with DESIGN's ``paper_rescaled`` objective, and pinograsp's default (auto chart, ``weighted``
objective). Runs whose result.json exists are not redone.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from pinograsp.config import load_run_config
from pinograsp.experiments import run
from pinograsp.record import read_run_record

ROOT = Path(__file__).resolve().parents[1]
PAPER = {"parallelepiped": (11.08, 26.38, 47.6), "duck": (13.036, 21.85, 90.0)}
VARIANTS = {
    "paper": ("paper_{obj}.yaml", []),
    "paper_rescaled": ("paper_{obj}.yaml", ["objective.kind=paper_rescaled"]),
    "default": ("default.yaml", ["object.name={obj}"]),
}


def fmt(values, digits=4):
    v = np.asarray(values, float)
    return f"{np.median(v):.{digits}g} [{v.min():.{digits}g}, {v.max():.{digits}g}]"


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2, 3, 4])
    parser.add_argument("--out", default=str(ROOT / "runs" / "reproduction"))
    args = parser.parse_args()
    rows = {}
    for obj in ("parallelepiped", "duck"):
        for variant, (config_name, extra) in VARIANTS.items():
            results = []
            for seed in args.seeds:
                out = Path(args.out) / obj / variant / f"seed{seed}"
                if (
                    not (out / "result.json").is_file()
                    or json.loads((out / "result.json").read_text()).get("status") != "completed"
                ):
                    overrides = [s.format(obj=obj) for s in extra] + [
                        f"seed={seed}",
                        f"name={obj}_{variant}",
                    ]
                    config, base = load_run_config(
                        ROOT / "configs" / config_name.format(obj=obj), overrides
                    )
                    run(config, out, base)
                results.append(read_run_record(out))
            rows[obj, variant] = results
            print(f"done {obj} {variant}", flush=True)

    print(
        "\n| object | variant | initial Q | final Q | final/initial | final n_c | final ε | PSO evaluations | seed-search evaluations | wall time [s] |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|")
    for obj, (qi, qf, t) in PAPER.items():
        print(f"| {obj} | paper (MATLAB) | {qi} | {qf} | {qf / qi:.3g} | – | – | 10000 | – | {t} |")
        for variant in VARIANTS:
            rs = rows[obj, variant]
            qi_ = [r.initial.quality for r in rs]
            qf_ = [r.final.quality for r in rs]
            ratio = [f / i if i > 0 else np.nan for i, f in zip(qi_, qf_, strict=True)]
            nc = [r.final.condition for r in rs]
            eps = [r.final.epsilon for r in rs]
            ratio_txt = fmt(ratio, 3) if np.all(np.isfinite(ratio)) else "n/a (initial Q <= 0)"
            print(
                f"| {obj} | {variant} | {fmt(qi_)} | {fmt(qf_)} | {ratio_txt} | {fmt(nc, 3)} | {fmt(eps, 3)} | "
                f"{rs[0].evaluations} | {fmt([r.seed_evaluations for r in rs], 4)} | {fmt([r.wall_time_s for r in rs], 3)} |"
            )
    print("\nmedian [min, max] over seeds", args.seeds)
    print("\nn_c of the initial and final grasps (median):")
    for (obj, variant), rs in rows.items():
        ni = np.median([r.initial.condition for r in rs])
        nf = np.median([r.final.condition for r in rs])
        print(f"  {obj:15s} {variant:15s} initial {ni:8.3g}  final {nf:8.3g}")


if __name__ == "__main__":
    main()
