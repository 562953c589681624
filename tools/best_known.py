"""Store the best grasps of a study as the best-known references (``docs/best_known.md``).

    python tools/best_known.py runs/best_known [--into pinograsp/data/best_known]

For each hand and object: the best feasible final grasp and the best that held in all six
directions of the simulated validation, with their runs' configurations and candidate vectors; a
stored reference of the same scoring is kept where it is better.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from pinograsp.best_known import references_from_study, store_references  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("study", type=Path)
    parser.add_argument("--into", type=Path, default=None)
    args = parser.parse_args()
    references = references_from_study(args.study)
    if not references:
        sys.exit(f"{args.study}: no completed feasible run with a candidate vector")
    for path in store_references(references, args.into):
        print(f"wrote {path}")
    for (hand, obj), ref in sorted(references.items()):
        holds = ref["holds"]["quality"] if ref["holds"] else "none"
        print(f"  {hand} / {obj}: best feasible Q {ref['feasible']['quality']:.6g} "
              f"({ref['feasible']['run']}), best that holds {holds}, from {ref['runs']} runs")


if __name__ == "__main__":
    main()
