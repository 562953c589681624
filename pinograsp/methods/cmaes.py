"""``cmaes``: the external baseline, CMA-ES from the ``cma`` package, with IPOP restarts.

The search runs in the box scaled to [0, 1]^n (``cma`` keeps candidates inside with its bound
handling), from the seed grasp with step size ``optimizer.cma_sigma`` (a fraction of the box) and
``optimizer.swarm_size`` candidates a generation. When ``cma`` stops a run (its own convergence
tests) before the budget is spent, a new one starts from the best grasp so far with twice the
population (IPOP, Auger & Hansen 2005). Every exact evaluation counts: the last generation is cut
to what the budget leaves (those candidates are scored, not told to ``cma``). Deterministic under
the run's seed (``cma`` is seeded from the run's generator).

``optimizer.palm_coordinates`` chooses what the search moves the palm in: the candidate's own
object frame (``object``), or relative to the grasp centre (``grasp_centre``,
:mod:`pinograsp.methods.coordinates`: a rotation step turns the hand about its fingertips), the
default configuration's choice since session 9 (``docs/best_known.md``).

``optimizer.palm_repair`` (800 in ``configs/default.yaml``, 0 otherwise): an infeasible start's
palm pose is searched alone first, its contacts (and so their epsilon) kept, until the grasp is
feasible or that many evaluations are spent, and the search starts from the best point the repair
found; likewise each fallback seed (:mod:`pinograsp.methods.palm_repair`; the fallback window
``optimizer.fallback_after`` does not count the repair's evaluations). A feasible start costs one
evaluation. With ``optimizer.palm_repair_all`` the alternatives are repaired at once and the best
feasible repair is the start (measured worse, off; ``docs/best_known.md`` "Session 15").

``optimizer.contact_patches`` [deg] (null, off, by default; 60 in ``configs/default.yaml``): each
run (the start, an IPOP restart, a fallback seed) fixes the smooth patch each finger's contact is
on, and a candidate whose contact the chart maps across a sharper edge has it put on the edge
instead (:class:`~pinograsp.surface_patches.PatchKeeper`; ``cma`` is told the asked point with
the kept candidate's score). On the box the best contacts sit on its edges
(``docs/evaluation.md``, "Contacts kept on their patches").

With rival starts (``seed_grasp.rival`` or ``rival_sets``, ``problem.rival``) the search from
the seeds and the searches from the rivals are raced (:func:`pinograsp.methods.race.rival_race`).

``optimizer.palm_polish`` (0, off, by default): the last that many evaluations search the palm
pose of the best feasible grasp alone, its contacts kept (:mod:`pinograsp.methods.palm_polish`;
1,500 of the 10,000 on the default configuration changed the 40 finals of the session-14 study
by -0.017 to +0.007, mean -0.0001, ``docs/best_known.md`` "Session 14").
"""

from __future__ import annotations

import time
import warnings

import numpy as np

from ..errors import PinograspError
from ..optimizers import HistoryPoint, OptimizationResult
from .coordinates import search_coordinates
from .problem import BoxProblem

#: candidates the run keeps (the best of all it scored) for a refinement after it
ARCHIVE_SIZE = 64


def cmaes(problem: BoxProblem, settings, rng: np.random.Generator) -> OptimizationResult:
    """CMA-ES with IPOP restarts on ``problem``, maximising (``cma`` minimises -Q); with
    ``optimizer.palm_polish`` > 0 and a grasp evaluator behind the problem, the last that many
    evaluations polish the best feasible grasp's palm pose, its contacts kept
    (:mod:`pinograsp.methods.palm_polish`; with no feasible grasp by then, the search goes on)."""
    polish = int(getattr(settings, "palm_polish", 0))
    if problem.rival is not None:  # seed_grasp.rival: the two starts raced
        if polish > 0:
            raise PinograspError(
                "cmaes with a rival start and optimizer.palm_polish is not built: the race "
                "does not polish its leader"
            )
        from .race import rival_race

        return rival_race(problem, settings, rng)
    floor = getattr(problem.evaluator, "floor", None)
    if polish <= 0 or floor is None or polish >= problem.budget:
        return run_cmaes(problem, settings, rng, problem.budget, "cmaes")
    from .palm_polish import palm_polish

    search = CmaesSearch(problem, settings, rng, problem.budget, "cmaes")
    try:
        search.advance(problem.budget - polish)
        if search.best_q < floor:  # nothing feasible to polish: the search goes on
            search.advance(problem.budget)
            return search.snapshot()
    except KeyboardInterrupt:
        search.status = "interrupted"
        return search.snapshot()
    x, q, spent, history, interrupted = palm_polish(
        problem, search.best_x, search.best_q, polish, rng, search.evaluations, search.t0
    )
    if interrupted:
        search.status = "interrupted"
    result = search.snapshot()
    gain = q - result.quality
    result.x, result.quality = x, q
    result.evaluations += spent
    result.history += history
    result.wall_time_s = time.perf_counter() - search.started
    result.info["palm_polish"] = {"evaluations": spent, "gain": gain}
    return result


def run_cmaes(
    problem: BoxProblem, settings, rng: np.random.Generator, budget: int, method: str
) -> OptimizationResult:
    """CMA-ES with IPOP restarts on ``budget`` evaluations; the result's ``swarm_x`` /
    ``swarm_quality`` hold the :data:`ARCHIVE_SIZE` best candidates scored (for a refinement)."""
    search = CmaesSearch(problem, settings, rng, budget, method)
    try:
        search.advance(budget)
    except KeyboardInterrupt:
        search.status = "interrupted"
    return search.snapshot()


class UnitBoxTransform:
    """``cma``'s bound handling for [0, 1]^n (``BoundTransform``'s piecewise linear-quadratic map
    from the search's genotypes into the box), applied to a whole generation at once.

    ``cma`` with ``bounds`` maps each candidate through ``BoxConstraintsLinQuadTransformation`` in
    Python, one by one (about a tenth of a 10,000-evaluation run); the search instead runs ``cma``
    unbounded and maps the generation here with the same elementwise operations, so every
    candidate, and so every run, is the same to the last bit (``tests/test_methods.py``). The
    bounded mode's other effects are kept: the start is the transform's inverse of the start in
    the box and ``maxstd`` is a third of the box (``cma``'s ``maxstd_boundrange``).
    """

    def __init__(self, n: int):
        from cma.boundary_handler import BoundTransform

        self.handler = BoundTransform([0.0, 1.0])
        tf = self.handler.bounds_tf
        tf.initialize(n)
        self.lb, self.ub, self.al, self.au = tf._lb, tf._ub, tf._al, tf._au

    def inverse(self, u: np.ndarray) -> np.ndarray:
        """(n,) a point of the box -> the genotype ``cma`` starts from."""
        return np.asarray(self.handler.inverse(np.array(u, dtype=float)))

    def __call__(self, Y: np.ndarray) -> np.ndarray:
        """Genotypes (N, n) -> points of the box (N, n) (``BoxConstraintsLinQuadTransformation``'s
        steps, in its order)."""
        lb, ub, al, au = self.lb, self.ub, self.al, self.au
        y = np.array(Y, dtype=float)
        lb_, ub_, al_, au_ = (np.broadcast_to(a, y.shape) for a in (lb, ub, al, au))
        idx = (y < lb - 2 * al - (ub - lb) / 2.0) | (y > ub + 2 * au + (ub - lb) / 2.0)
        if idx.any():
            r = 2 * (ub_[idx] - lb_[idx] + al_[idx] + au_[idx])
            start = lb_[idx] - 2 * al_[idx] - (ub_[idx] - lb_[idx]) / 2.0
            y[idx] -= r * ((y[idx] - start) // r)
        idx = y > ub + au
        if idx.any():
            y[idx] -= 2 * (y[idx] - ub_[idx] - au_[idx])
        idx = y < lb - al
        if idx.any():
            y[idx] += 2 * (lb_[idx] - al_[idx] - y[idx])
        idx = y < lb + al
        if idx.any():
            y[idx] = lb_[idx] + (y[idx] - (lb_[idx] - al_[idx])) ** 2 / 4 / al_[idx]
        idx = y > ub - au
        if idx.any():
            y[idx] = ub_[idx] - (y[idx] - (ub_[idx] + au_[idx])) ** 2 / 4 / au_[idx]
        return y


class CmaesSearch:
    """One CMA-ES search with IPOP restarts that can be advanced budget by budget.

    Args:
        problem: the box problem (its first seed is the start, else the box's centre).
        settings: the ``optimizer`` section (``swarm_size``, ``cma_sigma``).
        rng: seeds ``cma`` at every (re)start.
        budget: the most evaluations this search may ever get (``cma``'s ``maxfevals``).
        method: the name in the result.
        start: (n,) a start (a candidate) other than the problem's seed.

    The search point u in [0, 1]^n maps to the box of the search coordinates
    (``settings.palm_coordinates``) and from there to a candidate (:meth:`candidates`); the
    history, the best and the kept candidates are the problem's candidates.
    """

    def __init__(self, problem, settings, rng, budget: int, method: str, start=None):
        self.problem, self.settings, self.rng = problem, settings, rng
        self.budget, self.method = int(budget), method
        self.coordinates = search_coordinates(problem, settings)
        if self.coordinates is None:
            self.lower, self.span = problem.lower, problem.span
        else:
            self.lower = self.coordinates.lower
            self.span = self.coordinates.upper - self.coordinates.lower
        n = len(self.lower)
        self.started = time.perf_counter()
        self.t0 = problem.start_time if problem.start_time is not None else self.started
        seeded = start is None and problem.seeds is not None
        if seeded:
            start = problem.seeds[0]
        if start is None:
            centre = np.full(n, 0.5)
        else:
            centre = self._unit(start)
        # optimizer.contact_patches: each contact kept on the smooth patch its run starts on
        self.patch_angle = getattr(settings, "contact_patches", None)
        if getattr(problem, "evaluator", None) is None:
            self.patch_angle = None
        self.keeper, self._patch_labels = None, None
        self.best_u, self.best_q = np.clip(centre, 0.0, 1.0), -np.inf
        self.best_x = self.candidates(self.best_u[None])[0]
        self.evaluations, self.history, self.restarts = 0, [], 0
        self.kept_x, self.kept_q = np.empty((0, n)), np.empty(0)
        self.popsize = int(settings.swarm_size)
        self.status = "completed"
        self.es = None
        self.box = UnitBoxTransform(n)
        # further seeds (the contacts-first alternatives, then the approach seed: pinograsp.seed)
        # to start again from, one after the other, while nothing is feasible: each gets
        # fallback_after evaluations
        self.fallbacks = []
        if seeded and len(problem.seeds) > 1:
            self.fallbacks = [self._unit(x) for x in problem.seeds[1:]]
        self.fallbacks_used = 0
        # optimizer.palm_repair: the palm alone first, from the start and from each fallback
        self.repair_due = self.repair_more = True
        self.repairs = []

    def _unit(self, x: np.ndarray) -> np.ndarray:
        """A candidate (n,) -> its search point in [0, 1]^n (unclipped)."""
        x = np.asarray(x, float)
        if self.coordinates is not None:
            x = self.coordinates.coordinates(x)[0]
            self.coordinates.require_inside(x)
        return (x - self.lower) / self.span

    def _fallback_due(self, after: int) -> bool:
        """A fallback seed is left and the current start's search has had its ``after``
        evaluations (the palm repairs' are not counted: :meth:`_repair_start`)."""
        spent = self.evaluations - sum(r["evaluations"] for r in self.repairs)
        return bool(self.fallbacks) and spent >= after * (self.fallbacks_used + 1)

    def _fall_back(self) -> None:
        """With no feasible candidate yet, a new run (the first population) from the next
        fallback seed; with one, the fallbacks are dropped."""
        floor = getattr(self.problem.evaluator, "floor", None)
        if floor is None or self.best_q >= floor:
            self.fallbacks = []
            return
        self.fallbacks_used += 1
        self.best_u = np.clip(self.fallbacks.pop(0), 0.0, 1.0)
        self.popsize = int(self.settings.swarm_size)
        self.es = None
        self.keeper = None  # the next run's start sets the patches
        self.repair_due = self.repair_more

    def _score(self, U: np.ndarray) -> np.ndarray:
        """Score search points U (N, n) (N exact evaluations): the best, the kept candidates
        and the history follow; the scores (N,)."""
        X = self.candidates(U)
        q = np.asarray(self.problem.objective(X), float)
        self.evaluations += len(U)
        k = int(np.argmax(q))
        if q[k] > self.best_q:
            self.best_q, self.best_u = float(q[k]), np.clip(U[k], 0.0, 1.0)
            self.best_x = X[k].copy()
        kept_x = np.vstack([self.kept_x, X])
        kept_q = np.concatenate([self.kept_q, q])
        order = np.argsort(-kept_q, kind="stable")[:ARCHIVE_SIZE]
        self.kept_x, self.kept_q = kept_x[order], kept_q[order]
        self.history.append(
            HistoryPoint(self.evaluations, time.perf_counter() - self.t0, self.best_q)
        )
        return q

    def _repair_start(self, until: int) -> None:
        """``optimizer.palm_repair`` > 0: before the first run from a start (the seed, or a
        fallback seed), its palm pose alone is searched until the grasp is feasible
        (:mod:`pinograsp.methods.palm_repair`, at most that many evaluations, the start's own
        score included); the run then starts from the best point the repair found.

        With ``optimizer.palm_repair_all`` and an infeasible seed, every fallback seed but the
        last (the contacts-first alternatives; the last is the approach seed) is repaired too,
        and the search starts from the best feasible grasp any repair found; if none is, from
        the seed's repaired point, the repaired alternatives its fallbacks (not repaired
        again)."""
        self.repair_due = False
        per_seed = int(getattr(self.settings, "palm_repair", 0))
        floor = getattr(self.problem.evaluator, "floor", None)
        if per_seed <= 0 or floor is None:
            return
        u, feasible = self._repair(per_seed, until, floor)
        if feasible or not getattr(self.settings, "palm_repair_all", False):
            self.best_u = u
            return
        self.repair_more = False  # the alternatives are repaired here, once
        for i in range(len(self.fallbacks) - 1):
            self.fallbacks[i], _ = self._repair(per_seed, until, floor, self.fallbacks[i])
        if self.best_q < floor:  # else the search starts from the best any repair scored
            self.best_u = u

    def _repair(self, per_seed: int, until: int, floor: float, start=None):
        """One palm repair from ``start`` (default: :attr:`best_u`): its best point and whether
        it is feasible."""
        from .palm_repair import repair_palm

        start = self.best_u if start is None else np.clip(start, 0.0, 1.0)
        budget = min(per_seed, until - self.evaluations)
        u, q, spent = repair_palm(self._score, start, budget, floor, self.rng)
        self.repairs.append({"evaluations": spent, "feasible": bool(q >= floor)})
        return u, q >= floor

    def candidates(self, U: np.ndarray) -> np.ndarray:
        """Search points (N, n) in [0, 1]^n -> the problem's candidates (N, n); with
        ``optimizer.contact_patches``, each contact kept on its run's start's patch
        (:class:`~pinograsp.surface_patches.PatchKeeper`)."""
        Y = self.lower + np.clip(U, 0.0, 1.0) * self.span
        X = Y if self.coordinates is None else self.coordinates.candidates(Y)
        return X if self.keeper is None else self.keeper(X)

    def _keep_patches(self) -> None:
        """A new run (first, restart or fallback): its start's contacts set the patches. The
        start is the candidate of :attr:`best_u` as the current keeper gives it: after an IPOP
        restart the kept best grasp (:attr:`best_u` is the point ``cma`` asked for, whose own
        contacts may lie across an edge); at the first run and after a fallback there is no
        keeper, and the start is as given."""
        if self.patch_angle is None:
            return
        from ..surface_patches import PatchKeeper, smooth_patches

        evaluator = self.problem.evaluator
        if self._patch_labels is None:
            self._patch_labels = smooth_patches(evaluator.object, self.patch_angle)
        start = self.candidates(self.best_u[None])[0]
        self.keeper = PatchKeeper(evaluator, start, self.patch_angle, self._patch_labels)

    def snapshot(self) -> OptimizationResult:
        return OptimizationResult(
            x=self.best_x.copy(),
            quality=float(self.best_q),
            evaluations=self.evaluations,
            wall_time_s=time.perf_counter() - self.started,
            status=self.status,
            history=list(self.history),
            method=self.method,
            info={
                "restarts": self.restarts,
                "fell_back": self.fallbacks_used > 0,
                "fallbacks_used": self.fallbacks_used,
                "final_popsize": self.popsize,
                "palm_repairs": list(self.repairs),
                "palm_coordinates": getattr(self.settings, "palm_coordinates", "object"),
            },
            swarm_x=self.kept_x.copy(),
            swarm_quality=self.kept_q.copy(),
        )

    def advance(self, until: int) -> None:
        """Spend evaluations until ``until`` in all (at most :attr:`budget`)."""
        import cma

        problem = self.problem
        until = min(int(until), self.budget)
        after = int(getattr(self.settings, "fallback_after", self.budget))
        while self.evaluations < until:
            if self._fallback_due(after):
                self._fall_back()
            if self.es is None and self.repair_due:
                self._repair_start(until)
                if self.evaluations >= until:
                    break
            if self.es is None:
                self._keep_patches()
                options = {
                    "maxstd": np.full(len(self.best_u), 1.0 / 3.0),  # as with bounds [0, 1]
                    "popsize": self.popsize,
                    "seed": int(self.rng.integers(1, 2**31 - 1)),
                    "verbose": -9,
                    "maxfevals": self.budget - self.evaluations,
                }
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")  # cma's notes on its own settings
                    self.es = cma.CMAEvolutionStrategy(
                        self.box.inverse(self.best_u), self.settings.cma_sigma, options
                    )
            es = self.es
            while self.evaluations < until and not es.stop():
                if self._fallback_due(after):
                    break  # the outer loop falls back if nothing is feasible yet
                genotypes = es.ask()
                U = self.box(np.array(genotypes[: until - self.evaluations]))
                q = self._score(U)
                if len(U) == es.popsize:
                    es.tell(genotypes, list(-q))
                if problem.on_iteration is not None:
                    problem.on_iteration(self.snapshot())
            if es.stop():  # converged: IPOP, a new run from the best with twice the population
                if self.evaluations < self.budget:
                    self.restarts += 1
                    self.popsize *= 2
                self.es = None
