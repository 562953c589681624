"""The best distinct feasible grasps a search has evaluated (for the end-of-run validation).

A swarm collapses: its personal bests end within 0.1 % of the box of each other, the same grasp
for the simulation. The archive keeps, over the whole search, the best ``size`` feasible
candidates that differ from each other by more than ``threshold`` of the box in some coordinate
(a better candidate near an entry replaces it).
"""

from __future__ import annotations

import numpy as np


def distinct(x: np.ndarray, kept: list[np.ndarray], span: np.ndarray, threshold: float) -> bool:
    """``x`` (n,) differs from each of ``kept`` by more than ``threshold`` of ``span`` (n,) in
    some coordinate: the archive's rule, also for the validation's candidates and the further
    grasps (:mod:`pinograsp.further_grasps`)."""
    return all(np.abs((x - y) / span).max() > threshold for y in kept)


class DistinctArchive:
    """Best distinct feasible candidates seen.

    Args:
        lower, upper: (n,) the search box.
        size: how many to keep.
        threshold: distinct means max_i |x_i - y_i| / (upper_i - lower_i) > threshold.
    """

    #: distinct means more than this fraction of the box apart in some coordinate
    THRESHOLD = 0.02

    def __init__(
        self, lower: np.ndarray, upper: np.ndarray, size: int, threshold: float = THRESHOLD
    ):
        self.span = np.asarray(upper, float) - np.asarray(lower, float)
        self.size, self.threshold = int(size), float(threshold)
        self.x: list[np.ndarray] = []
        self.quality: list[float] = []

    def update(self, X: np.ndarray, quality: np.ndarray, feasible: np.ndarray) -> None:
        """Offer a batch (N, n) with its qualities (N,) and feasibility (N,)."""
        for k in np.flatnonzero(feasible)[np.argsort(-quality[feasible])]:
            x, q = np.asarray(X[k], float), float(quality[k])
            if self.x:
                dist = np.abs((np.array(self.x) - x) / self.span).max(axis=1)
                near = int(np.argmin(dist))
                if dist[near] <= self.threshold:
                    if q > self.quality[near]:
                        self.x[near], self.quality[near] = x.copy(), q
                    continue
            if len(self.x) < self.size:
                self.x.append(x.copy())
                self.quality.append(q)
            elif q > min(self.quality):
                worst = int(np.argmin(self.quality))
                self.x[worst], self.quality[worst] = x.copy(), q

    def best(self) -> list[tuple[np.ndarray, float]]:
        """The entries, best first."""
        order = np.argsort(self.quality)[::-1]
        return [(self.x[k], self.quality[k]) for k in order]
