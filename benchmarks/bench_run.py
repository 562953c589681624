"""A full 10,000-evaluation run of configs/paper_parallelepiped.yaml: wall time and its split.

    python benchmarks/bench_run.py [--evaluations 10000]

Target (issue 4): <= 20 s on a 2-core machine for the swarm, and under 60 s in any case. The
baseline in the same run is the same swarm with the wrench hulls computed in one thread.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from pinograsp.config import load_run_config
from pinograsp.optimizers import PSOSettings, run_pso
from pinograsp.seed import find_seed_grasp
from pinograsp.setup import build_setup

ROOT = Path(__file__).resolve().parents[1]


def one_run(threads: int, evaluations: int) -> dict:
    config, base = load_run_config(
        ROOT / "configs" / "paper_parallelepiped.yaml",
        [f"threads={threads}", f"optimizer.max_evaluations={evaluations}"],
    )
    setup = build_setup(config, base)
    ev = setup.evaluator
    rng = np.random.default_rng(config.seed)
    t0 = time.perf_counter()
    seed = find_seed_grasp(ev, rng)
    t_seed = time.perf_counter() - t0
    ev.timings.clear()
    t1 = time.perf_counter()
    result = run_pso(
        lambda X: ev.evaluate_batch(X).quality,
        ev.lower,
        ev.upper,
        PSOSettings(max_evaluations=evaluations),
        rng,
        seeds=seed.x[None],
        progress_label="",
    )
    t_pso = time.perf_counter() - t1
    ev.close()
    return {
        "seed": t_seed,
        "seed_evals": seed.evaluations,
        "pso": t_pso,
        "split": dict(ev.timings),
        "quality": (seed.result.quality, result.quality),
    }


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--evaluations", type=int, default=10_000)
    n = parser.parse_args().evaluations
    ours, base = one_run(2, n), one_run(1, n)
    s = ours["split"]
    rest = ours["pso"] - sum(v for k, v in s.items() if k != "evaluations")
    print(f"paper_parallelepiped, {n} PSO evaluations (seed 0)")
    print(f"  seed grasp search: {ours['seed']:.1f} s ({ours['seed_evals']} evaluations)")
    print(
        f"  swarm: {ours['pso']:.1f} s (target <= 20 s; must stay < 60 s); Q {ours['quality'][0]:.4g} -> {ours['quality'][1]:.4g}"
    )
    print(
        f"    chart {s['chart']:.2f} s, IK {s['ik']:.2f} s, FK + coal checks {s['coal_fk']:.2f} s, "
        f"wrench hulls {s['hull']:.2f} s, other checks {s['checks_other']:.2f} s, PSO loop and rest {rest:.2f} s"
    )
    print(
        f"  baseline (hulls in one thread): swarm {base['pso']:.1f} s, hulls {base['split']['hull']:.2f} s"
    )
    print(f"  ratio baseline / pinograsp (swarm): {base['pso'] / ours['pso']:.2f}")
    print(
        f"  total with the seed search: {ours['seed'] + ours['pso']:.1f} s (paper: 47.6 s in MATLAB)"
    )


if __name__ == "__main__":
    main()
