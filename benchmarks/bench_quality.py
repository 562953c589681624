"""Speed of epsilon, the charts and the signed distance (prints figures; not a test).

    python benchmarks/bench_quality.py

Targets (issue 3): epsilon <= 5 ms a call for 5 contacts x 8 edges. The baseline in the same run
is scipy's ConvexHull with its default options (no joggle).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
from scipy.spatial import ConvexHull

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _timing import median_time  # noqa: E402

from pinograsp.charts import make_chart  # noqa: E402
from pinograsp.contact import primitive_wrenches  # noqa: E402
from pinograsp.objects import load_object  # noqa: E402
from pinograsp.quality import ferrari_canny, wrench_space_volume  # noqa: E402


def main() -> None:
    box = load_object("parallelepiped")
    chart = make_chart("direction", box)
    rng = np.random.default_rng(0)
    grasps = []
    while len(grasps) < 30:  # force-closure grasps of 5 contacts on the box
        s = chart.map(chart.sample(rng, 5))
        if ferrari_canny(s.points, s.normals, torque_scale=box.torque_scale) > 0:
            grasps.append((s.points, s.normals))
    times, base, facets = [], [], []
    for p, n in grasps:
        times.append(
            median_time(
                lambda p=p, n=n: ferrari_canny(p, n, torque_scale=box.torque_scale), repeat=3
            )
        )
        W = primitive_wrenches(p, n, 0.4, 8, box.torque_scale)
        base.append(median_time(lambda W=W: ConvexHull(W), repeat=3))
        facets.append(len(ConvexHull(W, qhull_options="QJ").equations))
    t, b = float(np.median(times)), float(np.median(base))
    print("epsilon, 5 contacts x 8 edges, 30 force-closure grasps of the parallelepiped")
    print(
        f"  pinograsp ferrari_canny (rank check + qhull QJ): {t * 1e3:6.2f} ms median (target <= 5)"
    )
    print(f"  baseline ConvexHull default options:             {b * 1e3:6.2f} ms median")
    print(
        f"  ratio baseline / pinograsp: {b / t:.2f};  hull facets: median {np.median(facets):.0f}"
    )

    print("other objective terms on the same grasps (one call each, median)")
    for label, fn in (
        ("volume (hull of the 40 wrenches)", lambda p, n: wrench_space_volume(
            primitive_wrenches(p, n, 0.4, 8, box.torque_scale))),
        ("epsilon Linf, 4 edges", lambda p, n: ferrari_canny(
            p, n, num_edges=4, torque_scale=box.torque_scale, norm="Linf")),
    ):
        tl = [median_time(lambda p=p, n=n, fn=fn: fn(p, n), repeat=1) for p, n in grasps[:3]]
        print(f"  {label:34s} {np.median(tl) * 1e3:9.1f} ms")
    tl = median_time(lambda p=grasps[0][0], n=grasps[0][1]: ferrari_canny(
        p, n, torque_scale=box.torque_scale, norm="Linf"), repeat=1)
    print(f"  {'epsilon Linf, 8 edges (one grasp)':34s} {tl * 1e3:9.1f} ms")

    for name in ("parallelepiped", "duck"):
        obj = load_object(name)
        print(f"charts on {name}, one batch of 1000 coordinates")
        for kind in ("disc", "direction", "projection"):
            c = make_chart(kind, obj)
            coords = c.sample(rng, 1000)
            tm = median_time(lambda c=c, coords=coords: c.map(coords), repeat=5)
            print(f"  {kind:10s} {tm * 1e3:7.2f} ms a batch ({tm * 1e3:.2f} us a point)")
        x = rng.uniform(-0.08, 0.08, size=(1000, 3))
        ts = median_time(lambda obj=obj, x=x: obj.signed_distance(x), repeat=5)
        print(f"  signed distance: {ts * 1e3:.2f} ms for 1000 points ({ts * 1e3:.1f} us a point)")


if __name__ == "__main__":
    main()
