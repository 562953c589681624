"""Cost of the palm fit's link term, the finger-pair kernel against numpy's expression.

    python benchmarks/bench_palm_fit.py [--rows 24] [--tips | --no-tips]

The palm fit (:mod:`pinograsp.palm_fit`) scores ``cma`` generations of 24 palm poses, a few
hundred thousand poses a contacts-first seed search. For random DLR/HIT II configurations, the
time of one generation's finger-pair shortfalls by the kernel (``_pair_shortfalls_into``) and by
the numpy expression it replaced (gather, difference, norm, clamp), their ratio, and that both
give the same numbers bit for bit; then the whole link term (:meth:`LinkSamples.shortfalls`) and
the whole fit cost (:meth:`PalmFitter.cost`) a generation, for scale.
"""

from __future__ import annotations

import argparse

import numpy as np
from _timing import median_time

from pinograsp.config import validate_run_config
from pinograsp.palm_fit import LinkSamples, PalmFitter, _pair_shortfalls_into
from pinograsp.setup import build_setup


def numpy_pair_shortfalls(links: LinkSamples, points: np.ndarray) -> np.ndarray:
    """The expression the kernel replaced: (N, pairs) clearance shortfalls between fingers."""
    gaps = np.linalg.norm(points[:, links.pair_a] - points[:, links.pair_b], axis=2)
    return np.maximum(links.pair_gap - gaps, 0.0)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rows", type=int, default=24, help="poses a generation")
    parser.add_argument("--tips", action=argparse.BooleanOptionalAction, default=True)
    args = parser.parse_args()
    setup = build_setup(validate_run_config({"hand": {"name": "dlr_hit2"},
                                             "object": {"name": "parallelepiped"}}))
    hand, ev = setup.hand, setup.evaluator
    links = LinkSamples(hand, tips=args.tips)
    rng = np.random.default_rng(0)
    lo, hi = hand.model.lowerPositionLimit, hand.model.upperPositionLimit
    Q = lo + (hi - lo) * rng.random((args.rows, hand.nq))
    points = links.points_palm(Q)
    out = np.empty((args.rows, len(links.pair_a)))

    def kernel():
        _pair_shortfalls_into(points, links.pair_a, links.pair_b, links.pair_gap, out)

    kernel()  # compiles
    same = np.array_equal(out, numpy_pair_shortfalls(links, points))
    t_numpy = median_time(lambda: numpy_pair_shortfalls(links, points))
    t_kernel = median_time(kernel)
    print(f"{len(links.local)} link samples, {len(links.pair_a)} finger pairs, "
          f"{args.rows} poses a generation; equal bit for bit: {same}")
    print(f"pair term: numpy {t_numpy * 1e3:.3f} ms, kernel {t_kernel * 1e3:.3f} ms a generation; "
          f"numpy / kernel {t_numpy / t_kernel:.1f}")

    fitter = PalmFitter(ev, 0.1, tips=args.tips)
    targets = ev.object.closest_points(rng.normal(0, 0.05, (ev.n_fingers, 3)))[0].points
    Y = np.concatenate([rng.normal(0, 0.01, (args.rows, 3)),
                        rng.normal(0, 1.0, (args.rows, 3))], axis=1)
    t_all = median_time(lambda: fitter.cost(targets, Y))
    t, R = fitter.poses(targets, Y)
    t_links = median_time(lambda: links.shortfalls(ev.object, Q, t, R))  # the random Q above
    print(f"link term {t_links * 1e3:.3f} ms, whole fit cost {t_all * 1e3:.3f} ms a generation")
    ev.close()


if __name__ == "__main__":
    main()
