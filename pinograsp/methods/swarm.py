"""The swarm methods: ``pso`` (the paper's), ``pswarm`` (PSO + poll step), ``memetic`` (PSO with
IPOPT on the leader whenever the swarm stalls); the loop is :func:`pinograsp.optimizers.run_pso`."""

from __future__ import annotations

import numpy as np

from ..optimizers import OptimizationResult, PatternSearchSettings, PSOSettings, run_pso
from .problem import BoxProblem


def pso_settings(settings, budget: int) -> PSOSettings:
    """The :class:`PSOSettings` of an ``optimizer`` config section for ``budget`` evaluations."""
    return PSOSettings(
        swarm_size=settings.swarm_size,
        max_evaluations=budget,
        c1=settings.c1,
        c2=settings.c2,
        inertia_start=settings.inertia_start,
        inertia_end=settings.inertia_end,
        velocity_clamp=settings.velocity_clamp,
    )


def pattern_settings(settings) -> PatternSearchSettings:
    return PatternSearchSettings(
        settings.poll_alpha_start, settings.poll_expand, settings.poll_contract
    )


def swarm(
    problem: BoxProblem, settings, rng: np.random.Generator, budget: int | None = None, **extra
) -> OptimizationResult:
    """:func:`run_pso` on ``problem`` (``extra``: pattern_search / local_search options)."""
    return run_pso(
        problem.objective,
        problem.lower,
        problem.upper,
        pso_settings(settings, problem.budget if budget is None else budget),
        rng,
        seeds=problem.seeds,
        progress_label=problem.label,
        on_iteration=problem.on_iteration,
        **extra,
    )


def pso(problem: BoxProblem, settings, rng: np.random.Generator) -> OptimizationResult:
    """The paper's particle swarm, unchanged."""
    return swarm(problem, settings, rng)


def pswarm(problem: BoxProblem, settings, rng: np.random.Generator) -> OptimizationResult:
    """PSwarm (Vaz & Vicente 2007): PSO plus a coordinate poll around a stalled leader."""
    return swarm(problem, settings, rng, pattern_search=pattern_settings(settings))


def memetic(problem: BoxProblem, settings, rng: np.random.Generator) -> OptimizationResult:
    """PSO with an IPOPT refinement of the leader after an iteration that did not improve it
    (at most every ``refine_interval`` evaluations; each costs ``refine_rounds + 1``)."""
    from .local import make_refiner

    refiner = make_refiner(problem.evaluator, settings)

    def local_search(x: np.ndarray) -> tuple[np.ndarray, float, int]:
        out = refiner.refine(x)
        return out.x, float(out.result.quality), out.exact_evaluations

    return swarm(
        problem,
        settings,
        rng,
        local_search=local_search,
        local_interval=settings.refine_interval,
        local_cost=settings.refine_rounds + 1,
    )


__all__ = ["memetic", "pattern_settings", "pso", "pso_settings", "pswarm", "swarm"]
