"""The IPOPT refiner of a run's ``optimizer.refine_*`` settings and its share of the budget."""

from __future__ import annotations

from ..errors import PinograspError


def make_refiner(evaluator, settings):
    """The IPOPT :class:`~pinograsp.refinement.GraspRefiner` of the ``optimizer.refine_*``
    settings."""
    from ..refinement import GraspRefiner, RefinementSettings

    if evaluator is None:
        raise PinograspError("refining methods need the problem's grasp evaluator")
    return GraspRefiner(
        evaluator,
        RefinementSettings(
            rounds=settings.refine_rounds,
            facets=settings.refine_facets,
            max_iterations=settings.refine_max_iterations,
            trust_radius=settings.refine_trust_radius,
            surface_model=settings.refine_surface_model,
            epsilon_model=settings.refine_epsilon_model,
            hessian=settings.refine_hessian,
        ),
    )


def refinement_reserve(settings) -> int:
    """Exact evaluations the refinements may spend: one start re-scoring and one per round."""
    return settings.refine_starts * (settings.refine_rounds + 1)
