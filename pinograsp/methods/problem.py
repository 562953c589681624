"""The search problem every method solves: maximise a batched objective over a box, on a budget."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..errors import PinograspError


@dataclass(frozen=True)
class BoxProblem:
    """Maximise ``objective`` over the box [lower, upper] with ``budget`` exact evaluations.

    Attributes:
        lower, upper: (n,) bounds.
        objective: candidates (N, n) -> scores (N,), every call counted against the budget.
        budget: exact evaluations the method may spend (methods that refine keep part of it for
            their refinements' re-scorings, :func:`pinograsp.methods.reserved_evaluations`).
        seeds: (s, n) starting candidates (the seed grasp), or None.
        rival: (n,) a second start that ``cmaes`` races against the first
            (``seed_grasp.rival``), (k, n) k further starts (``seed_grasp.rival_sets``), or
            None.
        label: text before the progress bar.
        on_iteration: called with the :class:`~pinograsp.optimizers.OptimizationResult` so far
            after every iteration (checkpoints).
        evaluator: the :class:`~pinograsp.evaluation.GraspEvaluator` behind ``objective``, for
            methods that refine grasps with IPOPT (None for a plain box problem).
        start_time: ``time.perf_counter()`` of the run's start (history times are counted from it).
    """

    lower: np.ndarray
    upper: np.ndarray
    objective: Callable[[np.ndarray], np.ndarray]
    budget: int
    seeds: np.ndarray | None = None
    rival: np.ndarray | None = None
    label: str = "search"
    on_iteration: Callable | None = None
    evaluator: object | None = None
    start_time: float | None = None

    def __post_init__(self) -> None:
        lo, hi = np.asarray(self.lower, float), np.asarray(self.upper, float)
        if lo.shape != hi.shape or lo.ndim != 1 or not np.all(lo < hi):
            raise PinograspError("a box problem needs (n,) bounds with lower < upper")
        object.__setattr__(self, "lower", lo)
        object.__setattr__(self, "upper", hi)
        if self.budget < 1:
            raise PinograspError(f"the budget must be at least 1 evaluation, got {self.budget}")

    @property
    def span(self) -> np.ndarray:
        return self.upper - self.lower
