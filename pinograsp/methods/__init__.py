"""Search methods in one registry with one dispatch point (``docs/architecture.md``).

A method is a function ``(problem: BoxProblem, settings, rng) -> OptimizationResult`` where
``settings`` is the run's ``optimizer`` section. :data:`METHODS` maps its name to a
:class:`Method`, which also says how much of the budget it keeps for refinements and whether it
needs the objective's smooth surrogates (IPOPT). The budget rules live here:
:func:`check_budget` is what the configuration checks before any evaluation is spent.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from ..errors import ConfigError, UnknownNameError
from .cmaes import cmaes
from .local import make_refiner, refinement_reserve
from .problem import BoxProblem
from .race import cmaes_race
from .refine import cmaes_hybrid, hybrid, pswarm_hybrid
from .swarm import memetic, pso, pswarm


@dataclass(frozen=True)
class Method:
    """A registered search method.

    Attributes:
        name: as in ``optimizer.method``.
        run: ``(problem, settings, rng) -> OptimizationResult``.
        description: one line for the docs and the config schema.
        reserve: settings -> exact evaluations kept out of the swarm for refinements.
        refines: uses the IPOPT refinement (the objective's terms need smooth surrogates).
    """

    name: str
    run: Callable
    description: str
    reserve: Callable = lambda settings: 0
    refines: bool = False


METHODS: dict[str, Method] = {
    m.name: m
    for m in (
        Method("pso", pso, "the paper's particle swarm"),
        Method("pswarm", pswarm, "PSO + a coordinate poll around a stalled leader (PSwarm)"),
        Method(
            "hybrid",
            hybrid,
            "PSO, then IPOPT from the best distinct particles",
            reserve=refinement_reserve,
            refines=True,
        ),
        Method(
            "pswarm_hybrid",
            pswarm_hybrid,
            "PSwarm, then IPOPT from the best distinct particles",
            reserve=refinement_reserve,
            refines=True,
        ),
        Method(
            "memetic",
            memetic,
            "PSO with IPOPT on the leader whenever an iteration does not improve it",
            refines=True,
        ),
        Method("cmaes", cmaes, "CMA-ES (the cma package) with IPOP restarts: an external baseline"),
        Method(
            "cmaes_race",
            cmaes_race,
            "CMA-ES from several distinct seed grasps, then the best one to the end",
        ),
        Method(
            "cmaes_hybrid",
            cmaes_hybrid,
            "CMA-ES, then IPOPT from the best distinct candidates it scored",
            reserve=refinement_reserve,
            refines=True,
        ),
    )
}


def get_method(name: str) -> Method:
    """The registered method ``name`` (:class:`UnknownNameError` listing the methods)."""
    if name not in METHODS:
        raise UnknownNameError("search method", name, METHODS)
    return METHODS[name]


def check_budget(settings) -> None:
    """The budget rules of ``settings`` (an ``optimizer`` section): the swarm's share of
    ``max_evaluations`` must hold at least one full swarm iteration.

    Raises:
        ConfigError: naming the shortfall.
    """
    method = get_method(settings.method)
    reserve = method.reserve(settings)
    if settings.max_evaluations - reserve < settings.swarm_size:
        extra = (
            f" + {reserve} (the refinements' exact evaluations: refine_starts x "
            "(refine_rounds + 1))"
            if reserve
            else ""
        )
        raise ConfigError(
            f"optimizer.max_evaluations = {settings.max_evaluations} is too small for method "
            f"{method.name!r}: it needs at least swarm_size ({settings.swarm_size}){extra}"
        )


def run_method(problem: BoxProblem, settings, rng):
    """Dispatch: run ``settings.method`` on ``problem``."""
    check_budget(settings)
    return get_method(settings.method).run(problem, settings, rng)


__all__ = [
    "METHODS",
    "BoxProblem",
    "Method",
    "check_budget",
    "get_method",
    "make_refiner",
    "run_method",
]
