"""The refinement's trust-region loop around one evaluator (``docs/refinement.md``)."""

from __future__ import annotations

import time
from dataclasses import dataclass

import casadi as ca
import numpy as np
from scipy.spatial.transform import Rotation

from .. import interrupts
from ..casadi_kinematics import CasadiKinematics
from ..evaluation import EvaluationResult, GraspEvaluator
from ..spatial import PalmPose
from .rounds import RoundData, SurfaceFitter, exchange_facets, round_data
from .settings import RefinementResult, RefinementSettings, _why, check_refinable
from .structure import NLPStructure, build_structure

#: IPOPT statuses of a solve that a signal ended (CasADi catches the KeyboardInterrupt)
_INTERRUPTED_STATUSES = ("User_Requested_Stop",)


@dataclass
class RoundNLP:
    """One round's NLP with its parameters substituted: ``z`` the variables (q, palm position,
    palm rotation vector, then (u, v) per contact: nq + 6 + 2F), ``f`` (minus the surrogate) and
    ``g``, and functions of z alone: ``surrogate``, ``epsilon_surrogate``, ``iota`` (~ 1 / n_c);
    ``data`` the round's numbers."""

    data: RoundData
    z: ca.SX
    f: ca.SX
    g: ca.SX
    surrogate: ca.Function
    epsilon_surrogate: ca.Function
    iota: ca.Function


class GraspRefiner:
    """Builds and solves the refinement NLP for one evaluator (hand, object, chart, objective).

    The NLP's structure (the kinematics, the constraint and objective expressions, IPOPT's
    derivative functions) is built once per refiner, with everything a round changes — the
    start's palm rotation, the contacts' face planes, the hull facets' normals, the
    linearisations of the link distances, the soft-extremum temperatures — as CasADi parameters;
    a round only computes those numbers and calls the solver. (Building the solver costs about
    ten IPOPT solves; doing it once instead of every round is what keeps a refinement near 1 s.)
    """

    def __init__(self, evaluator: GraspEvaluator, settings: RefinementSettings | None = None):
        check_refinable(evaluator.objective)
        self.evaluator = evaluator
        self.settings = settings or RefinementSettings()
        self.hand = evaluator.hand
        self._kin = CasadiKinematics(self.hand.model)
        self._structure: NLPStructure | None = None
        self._solver = None
        self._surfaces = SurfaceFitter(evaluator.object, self.settings)

    @property
    def structure(self) -> NLPStructure:
        """The NLP's structure (built on first use, once per refiner)."""
        if self._structure is None:
            self._structure = build_structure(self.evaluator, self.settings, self._kin)
        return self._structure

    def _get_solver(self):
        if self._solver is None:
            st = self.structure
            options = {
                "print_time": False,
                "ipopt": {
                    "print_level": 0,
                    "max_iter": self.settings.max_iterations,
                    "sb": "yes",
                    "hessian_approximation": self.settings.hessian,
                },
            }
            problem = {"x": st.z, "p": st.p, "f": st.f, "g": st.g}
            self._solver = ca.nlpsol("refine", "ipopt", problem, options)
        return self._solver

    def local_surfaces(self, points: np.ndarray, faces: np.ndarray):
        """:meth:`SurfaceFitter.local_surfaces` of the evaluator's object."""
        return self._surfaces.local_surfaces(points, faces)

    def round_data(self, start: EvaluationResult, shrink: float = 1.0) -> RoundData:
        """:func:`~pinograsp.refinement.rounds.round_data` around ``start``."""
        return round_data(
            self.structure, self.evaluator, self.settings, self._surfaces, start, shrink
        )

    def build(self, start: EvaluationResult) -> RoundNLP:
        """The NLP around ``start``, inspectable before IPOPT runs (:class:`RoundNLP`)."""
        st = self.structure
        data = self.round_data(start)
        p = ca.DM(data.p)
        z = st.z
        return RoundNLP(
            data=data,
            z=z,
            f=ca.substitute(st.f, st.p, p),
            g=ca.substitute(st.g, st.p, p),
            surrogate=ca.Function("surrogate", [z], [st.surrogate(z, p)]),
            epsilon_surrogate=ca.Function("epsilon_surrogate", [z], [st.epsilon_surrogate(z, p)]),
            iota=ca.Function("iota", [z], [st.iota(z, p)]),
        )

    def lift(self, nlp: RoundNLP, z: np.ndarray) -> np.ndarray:
        """z with its contact coordinates (u, v) set where the fingertips of its q and palm touch
        the local surface models (a fixed-point iteration of tip = s(u, v) + r n(u, v))."""
        st, nq, F = self.structure, self.hand.nq, len(self.hand.fingers)
        z = np.array(z, dtype=float)
        palm_R = nlp.data.R0 @ Rotation.from_rotvec(z[nq + 3 : nq + 6]).as_matrix()
        tips = self.hand.tip_positions(z[:nq], PalmPose(z[nq : nq + 3], palm_R))
        values = nlp.data.values
        frames = np.asarray(values["frame"]).reshape(F, 3, 3)
        anchors = np.asarray(values["anchor"])
        r = self.hand.fingertip_radius
        for _ in range(20):
            normals = np.asarray(st.contact_normals(z, nlp.data.p))
            offset = tips - r * normals - anchors
            z[nq + 6 :] = np.einsum("fkj,fj->fk", frames[:, :2, :], offset).ravel()
        return z

    def tracking(
        self, start: EvaluationResult, samples: int = 200, scale: float = 0.01, seed: int = 0
    ) -> tuple[float, int]:
        """How well the surrogate ranks grasps around ``start`` as the exact Q does.

        ``samples`` random joint perturbations (normal, ``scale`` [rad]) of the start, each
        mapped through the refinement's own re-projection and scored exactly; returns Spearman's
        rank correlation between surrogate and exact Q over the feasible ones, and their number.
        """
        from scipy.stats import spearmanr

        ev, nq = self.evaluator, self.hand.nq
        nlp = self.build(start)
        rng = np.random.default_rng(seed)
        surrogate, exact = [], []
        for _ in range(samples):
            z = nlp.data.z0.copy()
            z[:nq] = np.clip(
                z[:nq] + rng.normal(scale=scale, size=nq), self.hand.lower, self.hand.upper
            )
            z = self.lift(nlp, z)  # the contacts where these fingertips touch the local surfaces
            result = ev.evaluate(np.clip(self._candidate(nlp.data.R0, z), ev.lower, ev.upper))
            if result.feasible:
                surrogate.append(float(nlp.surrogate(z)))
                exact.append(result.quality)
        if len(exact) < 3:
            return float("nan"), len(exact)
        return float(spearmanr(surrogate, exact).statistic), len(exact)

    def _candidate(self, R0: np.ndarray, z: np.ndarray) -> np.ndarray:
        """NLP solution -> candidate vector of the exact evaluator (contacts re-projected)."""
        ev, nq = self.evaluator, self.hand.nq
        t, delta = z[nq : nq + 3], z[nq + 3 : nq + 6]
        palm = PalmPose(t, R0 @ Rotation.from_rotvec(delta).as_matrix())
        # the mesh points closest to the NLP's fingertip centres: for a face-interior point, the
        # exact evaluator's fingertip (point + r * face normal) is then where the NLP put it, so
        # the IK reaches it even where the mesh's face normals differ from the smooth model's
        tips = self.hand.tip_positions(z[:nq], palm)
        surface, _ = ev.object.closest_points(tips)
        coords = ev.chart.inverse(surface.points, surface.faces)
        return ev.encode(coords, palm)

    def _solve(self, data: RoundData, x0: np.ndarray, out: RefinementResult) -> np.ndarray | None:
        """One IPOPT solve of the round's NLP from x0; None (and the error recorded) on failure."""
        try:
            solver = self._get_solver()
            sol = solver(
                x0=x0,
                p=data.p,
                lbx=data.lbx,
                ubx=data.ubx,
                lbg=data.lbg,
                ubg=data.ubg,
            )
        except RuntimeError as exc:  # IPOPT failure: keep the best so far, record why
            out.ipopt_status.append(f"error: {exc}")
            return None
        stats = solver.stats()
        status = str(stats.get("return_status"))
        if status in _INTERRUPTED_STATUSES or interrupts.requested():
            out.ipopt_status.append(f"interrupted ({status})")
            raise KeyboardInterrupt("IPOPT was interrupted")  # CasADi swallowed the Ctrl-C
        out.ipopt_status.append(status)
        out.ipopt_iterations.append(int(stats.get("iter_count", 0)))
        return np.asarray(sol["x"]).ravel()

    def exchange_facets(self, data: RoundData, z: np.ndarray) -> bool:
        """:func:`~pinograsp.refinement.rounds.exchange_facets` for this refiner."""
        return exchange_facets(self.structure, self.settings, data, z)

    def refine(self, x: np.ndarray) -> RefinementResult:
        """Refine the grasp of candidate ``x``; never returns a worse or infeasible grasp."""
        start_time = time.perf_counter()
        ev = self.evaluator
        best_x = np.asarray(x, dtype=float)
        best = ev.evaluate(best_x)
        exact = 1
        out = RefinementResult(best_x, best, False, exact)
        if not best.feasible:
            out.ipopt_status.append("skipped: the input grasp is infeasible")
            out.wall_time_s = time.perf_counter() - start_time
            return out
        # a trust-region loop of at most ``rounds`` exact re-scorings: a rejected step halves the
        # contacts' trust radius (and the other step bounds) for the next solve, an accepted one
        # restores them; two rejections in a row end the refinement
        shrink, rejected = 1.0, 0
        while exact - 1 < self.settings.rounds:
            data = self.round_data(best, shrink)
            z = self._solve(data, data.z0, out)
            for _ in range(self.settings.exchanges):
                if z is None or not self.exchange_facets(data, z):
                    break
                z = self._solve(data, z, out)
            if z is None:
                break
            candidate = np.clip(self._candidate(data.R0, z), ev.lower, ev.upper)
            trial = ev.evaluate(candidate)
            exact += 1
            radius_mm = 1000 * self.settings.trust_radius * shrink
            if trial.feasible and trial.quality > best.quality:
                best_x, best, out.improved = candidate, trial, True
                out.steps.append(f"accepted ({radius_mm:.3g} mm)")
                shrink, rejected = 1.0, 0
            else:
                out.steps.append(f"rejected ({radius_mm:.3g} mm): " + (_why(trial) or "not better"))
                shrink, rejected = shrink / 2, rejected + 1
                if rejected == 2:
                    break
        out.x, out.result, out.exact_evaluations = best_x, best, exact
        out.wall_time_s = time.perf_counter() - start_time
        return out
