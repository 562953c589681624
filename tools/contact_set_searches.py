"""The run's search from each contact set of the contacts-first seed stage, one after the other.

    python tools/contact_set_searches.py --seed 101 --set object.name=duck \
        [--config configs/default.yaml] [--sets 4] [--draw run] [--out DIR] [--streams N]

A contacts-first run (``seed_grasp.method: contacts_first``, ``pinograsp/contacts_first.py``)
fits a palm to each of its hand-free contact sets and starts its search from one candidate,
always its set's best-scored: the best-scored of them all, or (the default configuration since
session 25, ``near_feasible`` with ``near_valid``) the sharpest set's among the feasible,
geometrically valid or nearly valid ones. This tool starts the run's search (the configuration's
optimizer and budget) from the best-scored candidate of *each* contact set instead, one search
per set, and prints for each the set's hand-free epsilon, its start's Q, the best Q after 500,
1,000, 2,000, 5,000 and 7,000 evaluations and at the end, and the final grasp's epsilon and n_c:
what a run of that seed would have reached from each of its contact sets, and how early a search
tells them apart (``docs/best_known.md``, "Session 24").

``--draw`` chooses the seed stage:

- ``run`` (default): the run's own, drawn from ``numpy.random.default_rng(seed)`` as a run
  draws it (the approach seed, then every set fitted together); each search continues the
  run's random stream from where the seed stage left it, so the search from the candidate the
  run chooses is the run's own search, bit for bit, unless the run's search falls back on its
  start's alternatives (an infeasible start not repaired within ``optimizer.fallback_after``
  evaluations) or the run starts from its approach seed: here each set's search has its one
  start.
- ``hand_free``: the hand-free search alone from ``default_rng(seed)`` (no approach seed first,
  so other sets), ``--sets`` of its polished sets each fitted alone (``default_rng([seed, j])``
  for set j), each search from ``default_rng(seed)``. Another draw of the same procedure: more
  sets per seed to look at.

With ``--streams N`` each set's start is searched N more times, the search of stream s of set j
drawing from ``numpy.random.default_rng([seed, j, s])``, and a second table gives each set's N
finals, their median and how many are within 5 % of the best feasible grasp known
(:mod:`pinograsp.best_known`, where the configuration is scored as its reference is): how much of
a search's outcome its start decides and how much its random stream (``docs/best_known.md``,
"Session 25").

With ``--out DIR`` each set's final grasp is written as ``DIR/set<j>.json`` (a run record's
``final`` entry with its ``x`` and contacts), which ``seed_grasp: {method: given, start: FILE}``
reads: ``configs/best_known_set_start.yaml`` runs the default search from one of them.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

#: evaluation counts at which each search's best so far is printed
MILESTONES = (500, 1000, 2000, 5000, 7000)


def set_starts(evaluator, config, seed: int, sets: int, draw: str):
    """Per contact set (sharpest first, at most ``sets``): (hand-free epsilon, the best-scored
    candidate vector (n,), its Q, the search's random generator)."""
    from pinograsp.contacts_first import contacts_first_candidates
    from pinograsp.hand_free import best_contact_sets
    from pinograsp.seed import (
        FIT_SETTINGS,
        HAND_FREE_SETTINGS,
        approach_seed_grasp,
        best_of_each_set,
    )

    sg = config.seed_grasp
    hand_free = {k: getattr(sg, f"hand_free_{k}") for k in HAND_FREE_SETTINGS}
    fit = {k: getattr(sg, f"fit_{k}") for k in FIT_SETTINGS}
    offset = (config.optimizer.palm_offset_range
              if config.optimizer.palm_coordinates == "grasp_centre" else None)

    def candidates(rng, found=None):
        return contacts_first_candidates(
            evaluator, rng, sg.contact_sets, sg.assignments, offset,
            fit_evaluations=sg.fit_evaluations, hand_free_evaluations=sg.hand_free_evaluations,
            hand_free=hand_free, fit=fit, found=found)

    def scored(group):
        return evaluator.evaluate_batch(np.stack([c.x for c in group])).quality

    if draw == "run":
        rng = np.random.default_rng(seed)
        approach_seed_grasp(evaluator, rng, sg.max_poses)
        found = candidates(rng)
        state = rng.bit_generator.state
        quality = scored(found)
        out = []
        for i in best_of_each_set(found, quality)[:sets]:
            search_rng = np.random.default_rng()
            search_rng.bit_generator.state = state
            out.append((found[i].epsilon, found[i].x, float(quality[i]), search_rng))
        return out
    polished = best_contact_sets(
        evaluator, np.random.default_rng(seed), max(sets, sg.hand_free_polished or sets),
        evaluations=sg.hand_free_evaluations, **hand_free)
    out = []
    for j, contact_set in enumerate(polished[:sets]):
        group = candidates(np.random.default_rng([seed, j]), [contact_set])
        if group:  # its best-scored candidate (its mirror image's among them)
            quality = scored(group)
            k = int(np.argmax(quality))
            out.append((contact_set.epsilon, group[k].x, float(quality[k]),
                        np.random.default_rng(seed)))
    return out


def stream_table(starts, seed: int, streams: int, search, reference) -> None:
    """Print each set's start searched ``streams`` times (stream s of set j from
    ``default_rng([seed, j, s])``): the finals, their median and how many are within
    :data:`~pinograsp.best_known.NEAR_BEST_GAP` of ``reference`` (a
    :class:`~pinograsp.best_known.BestKnown`, or None)."""
    from pinograsp.best_known import NEAR_BEST_GAP

    near = "n/a" if reference is None else f"{reference.feasible['quality']:.4f}"
    print(f"\n{streams} further streams a set (within 5 % of the best known, {near})\n")
    print("| set | hand-free epsilon | start Q | finals | median | within 5 % |")
    print("|---|---|---|---|---|---|")
    for j, (eps, x0, q0, _) in enumerate(starts):
        finals = [float(search(x0, np.random.default_rng([seed, j, s])).quality)
                  for s in range(streams)]
        reached = "n/a" if reference is None else \
            f"{sum(reference.gap(q) <= NEAR_BEST_GAP for q in finals)}/{streams}"
        print(f"| {j} | {eps:.4f} | {q0:.4f} | " + ", ".join(f"{q:.4f}" for q in finals)
              + f" | {np.median(finals):.4f} | {reached} |", flush=True)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seed", type=int, required=True)
    parser.add_argument("--config", type=Path, default=Path("configs/default.yaml"))
    parser.add_argument("--sets", type=int, default=4, help="contact sets searched, sharpest first")
    parser.add_argument("--draw", choices=("run", "hand_free"), default="run")
    parser.add_argument("--out", type=Path, default=None, help="a directory for the final grasps")
    parser.add_argument("--streams", type=int, default=0,
                        help="further searches of each set's start, each on its own random stream")
    parser.add_argument("--set", action="append", default=[], help="a configuration override")
    args = parser.parse_args(argv)

    from pinograsp.best_known import reference_for
    from pinograsp.config import load_run_config
    from pinograsp.errors import PinograspError
    from pinograsp.experiments import grasp_record
    from pinograsp.files import write_json_atomic
    from pinograsp.methods import BoxProblem, run_method
    from pinograsp.setup import build_setup

    try:
        if args.streams < 0:
            raise PinograspError(f"--streams must be 0 or more, got {args.streams}")
        config, base = load_run_config(args.config, [*args.set, f"seed={args.seed}"])
        if config.seed_grasp.method != "contacts_first":
            raise PinograspError(
                f"contact_set_searches needs seed_grasp.method contacts_first, the "
                f"configuration has {config.seed_grasp.method}")
        if config.seed_grasp.draws != 1:
            raise PinograspError(
                f"contact_set_searches replays one hand-free draw, the configuration has "
                f"seed_grasp.draws {config.seed_grasp.draws}: set seed_grasp.draws=1 (--draw "
                f"hand_free gives other draws)")
        setup = build_setup(config, base)
        ev = setup.evaluator
        if args.out is not None:
            args.out.mkdir(parents=True, exist_ok=True)
        reference = reference_for(config.model_dump())
        started = time.perf_counter()
        starts = set_starts(ev, config, args.seed, args.sets, args.draw)
        print(f"seed stage ({args.draw}): {len(starts)} contact sets, "
              f"{time.perf_counter() - started:.0f} s")
        print("| set | hand-free epsilon | start Q | "
              + " | ".join(f"best at {m}" for m in MILESTONES) + " | final Q | epsilon | n_c |")
        print("|---" * (7 + len(MILESTONES)) + "|")

        def search(x0, rng):
            problem = BoxProblem(ev.lower, ev.upper, lambda Z: ev.evaluate_batch(Z).quality,
                                 budget=config.optimizer.max_evaluations, seeds=x0[None],
                                 label="x", evaluator=ev)
            return run_method(problem, config.optimizer, rng)

        for j, (eps, x0, q0, rng) in enumerate(starts):
            result = search(x0, rng)
            final = ev.evaluate(result.x)
            at = [max([h.best_quality for h in result.history if h.evaluations <= m],
                      default=float("nan")) for m in MILESTONES]
            print(f"| {j} | {eps:.4f} | {q0:.4f} | " + " | ".join(f"{v:.4f}" for v in at)
                  + f" | {final.quality:.4f} | {final.epsilon:.4f} | "
                  f"{final.condition_number:.2f} |", flush=True)
            if args.out is not None:
                write_json_atomic(args.out / f"set{j}.json",
                                  {"schema_version": 2, "final": grasp_record(setup, final)})
        if args.streams > 0:
            stream_table(starts, args.seed, args.streams, search, reference)
        ev.close()
    except PinograspError as exc:
        print(f"contact_set_searches: error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
