"""Local refinement of a grasp with CasADi + IPOPT (in place of the paper's pattern search).

A refinement is a trust-region loop: an NLP around the current grasp is solved with IPOPT
(MUMPS); its fingertips are projected onto the mesh, turned back into a candidate vector through
the chart's inverse, and re-scored by the exact evaluator. A step is accepted only if the exact
grasp is feasible and better; a rejected step halves the trust radius and the other step bounds
for the next solve, and two rejections in a row end the refinement. So the refinement never
returns a worse grasp. ``rounds`` bounds the exact re-scorings (the hybrid counts them against its
budget).

The NLP (all in the object frame; docs/refinement.md has the derivations and the evidence):

- variables: the joint coordinates q (within limits, ``limit_margin`` inside them), the palm
  position t and a rotation vector delta on top of the start's palm rotation R0, and two
  coordinates (u_i, v_i) per contact in its tangent plane;
- local surface model at each contact: the height h(u, v) = a u^2 + b u v + c v^2 along the face
  normal of a least-squares quadric fitted to the mesh vertices around it (``surface_model =
  "quadric"``; zero curvature gives the face plane, ``"plane"``); the contact point s_i(u, v)
  and its normal n_i(u, v) follow from it, the fingertip sphere touches it (c_i(q, t, delta) =
  s_i + r n_i), and the trust region u^2 + v^2 <= ``trust_radius``^2 keeps the contact where the
  fit holds;
- links out of the object: points along every capsule axis keep their (linearised, exact) signed
  distance at least the capsule radius; fingers apart: the closest points of every pair of
  segments (capsules, fingertip spheres) of different fingers keep their linearised separation;
- the objective: a smooth surrogate of Q (same kind, same weights). The friction pyramids turn
  with the normals n_i. epsilon -> a soft-min of the distances from the origin to the
  least-squares hyperplanes a_k . w = 1 through the wrenches that span each of the hull's closest
  facets (``epsilon_model = "facet_planes"``): exact (1 / |a_k|) while those wrenches stay
  coplanar, and the plane turns with them; qhull's joggled simplices of one facet are merged
  first. When the NLP's solution moves far enough that another facet of the hull of its own
  wrenches binds, that facet joins the set and the NLP is solved again (``exchanges``). The older
  ``"support"`` model (support values along the facets' fixed normals) is kept for comparison:
  it cannot follow a turning facet and fails the known-optimum test (docs/refinement.md).
  1 / n_c(H) = sigma_min / sigma_max from the per-finger blocks of the contact-point Jacobians:
  each block's extreme Gram eigenvalues in closed form (Smith 1961 for 3 x 3), a soft-max of the
  largest and a soft-min of the smallest across fingers.

The NLP's structure is built once per refiner with everything a round changes as CasADi
parameters, so a round costs one IPOPT solve, not a rebuild.

Layout: :mod:`.settings` (settings, result, the objective's surrogate), :mod:`.structure` (the
symbolic NLP, once per refiner), :mod:`.rounds` (one round's numbers and the facet exchange),
:mod:`.refiner` (the trust-region loop).
"""

from .refiner import GraspRefiner, RoundNLP
from .rounds import RoundData, SurfaceFitter
from .settings import (
    RefinementError,
    RefinementResult,
    RefinementSettings,
    check_refinable,
    objective_surrogate,
)
from .structure import NLPStructure

__all__ = [
    "GraspRefiner",
    "NLPStructure",
    "RefinementError",
    "RefinementResult",
    "RefinementSettings",
    "RoundData",
    "RoundNLP",
    "SurfaceFitter",
    "check_refinable",
    "objective_surrogate",
]
