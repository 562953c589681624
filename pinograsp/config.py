"""Run configurations: YAML -> validated, defaults filled in (pydantic models with a strict schema).

Every section forbids unknown keys; a typo is reported with the key's path and the valid keys, e.g.
``unknown key 'optimiser' in the run configuration; valid keys: chart, contact, ...``.
``--set a.b=value`` overrides parse ``value`` as YAML before validation.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Literal

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from .charts import PROJECTION_MARGIN
from .contact import DEFAULT_MU, DEFAULT_NUM_EDGES
from .contact_models import DEFAULT_TORSION
from .errors import ConfigError, MissingFileError, PinograspError
from .evaluation import Tolerances
from .objectives import DEFAULT_ISOTROPY_WEIGHT, DEFAULT_RHO_WEIGHT
from .optimizers import PatternSearchSettings, PSOSettings
from .plan import SqueezeSettings
from .refinement.settings import RefinementSettings
from .seed import SEED_DEFAULTS
from .sim.decomposition import COACD_THRESHOLD
from .sim.mjcf import SceneSettings
from .sim.protocol import ProtocolSettings

# every default below is read from the class or constant that owns it (one home per default)
_TOL, _SQUEEZE, _SCENE, _PROTOCOL = Tolerances(), SqueezeSettings(), SceneSettings(), ProtocolSettings()
_PSO, _POLL, _REFINE = PSOSettings(), PatternSearchSettings(), RefinementSettings()


class ConfigSection(BaseModel):
    """A configuration section: unknown keys, NaN and infinities are refused."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class HandConfig(ConfigSection):
    """``{name: dlr_hit2}`` or ``{urdf: path, metadata: path}`` (paths relative to the config)."""

    name: str | None = None
    urdf: str | None = None
    metadata: str | None = None

    @model_validator(mode="before")
    @classmethod
    def _one_source(cls, data: Any) -> Any:
        if isinstance(data, dict):
            if data.get("name") is None and data.get("metadata") is None:
                if data.get("urdf") is not None:
                    raise ValueError("hand.urdf needs hand.metadata (the fingertip frames)")
                return {**data, "name": "dlr_hit2"}
            if data.get("name") is not None and (data.get("urdf") or data.get("metadata")):
                raise ValueError("give hand.name or hand.urdf + hand.metadata, not both")
        return data


class ObjectConfig(ConfigSection):
    """``{name: parallelepiped}`` or ``{path: mesh.stl, scale: 0.001}``."""

    name: str | None = None
    path: str | None = None
    scale: float = Field(1.0, gt=0)

    @model_validator(mode="before")
    @classmethod
    def _one_source(cls, data: Any) -> Any:
        if isinstance(data, dict):
            if data.get("name") is None and data.get("path") is None:
                return {**data, "name": "parallelepiped"}
            if data.get("name") is not None and data.get("path") is not None:
                raise ValueError("give object.name or object.path, not both")
        return data


class ChartConfig(ConfigSection):
    kind: Literal["auto", "disc", "direction", "projection"] = "auto"
    removed_face: int = Field(0, ge=0, description="disc: the triangle removed")
    weights: Literal["mean_value", "tutte"] = "mean_value"
    margin: float = Field(PROJECTION_MARGIN, ge=0, description="projection: bounding-box margin (fraction)")

    def options(self) -> dict[str, Any]:
        if self.kind == "disc":
            return {"removed_face": self.removed_face, "weights": self.weights}
        if self.kind == "projection":
            return {"margin": self.margin}
        return {}


class ContactConfig(ConfigSection):
    """The contact model (``docs/quality.md``; models in :mod:`pinograsp.contact_models`)."""

    model: Literal["point", "soft_finger"] = Field(
        "point", description="point (Coulomb friction) or soft_finger (plus torsional friction)"
    )
    mu: float = Field(DEFAULT_MU, ge=0)
    num_edges: int = Field(
        DEFAULT_NUM_EDGES, ge=3, description="friction pyramid edges (1 or 2 span no cone)"
    )
    torsion: float = Field(
        DEFAULT_TORSION, ge=0, description="soft_finger: [m] torsional friction gamma, "
        "|moment about the normal| <= gamma * normal force"
    )
    torque_scale: float | None = Field(None, gt=0, description="[m]; null: the object's max radius")

    def model_parameters(self) -> dict[str, Any]:
        """The keyword arguments of the chosen model."""
        parameters: dict[str, Any] = {"mu": self.mu, "num_edges": self.num_edges}
        if self.model == "soft_finger":
            parameters["torsion"] = self.torsion
        return parameters

    def make_model(self):
        """The :class:`~pinograsp.contact_models.ContactModel` this section describes."""
        from .contact_models import make_contact_model

        return make_contact_model(self.model, **self.model_parameters())


class ObjectiveConfig(ConfigSection):
    """Q: a preset ``kind`` or ``terms: {name: weight}`` (``docs/quality.md``)."""

    kind: Literal["paper", "paper_rescaled", "weighted", "terms"] = "weighted"
    rho_weight: float = Field(DEFAULT_RHO_WEIGHT, ge=0, description="weighted: epsilon's weight")
    isotropy_weight: float = Field(
        DEFAULT_ISOTROPY_WEIGHT, ge=0, description="weighted: the weight of 1 / n_c"
    )
    terms: dict[str, float] | None = Field(
        None, description="term name -> weight (implies kind: terms); terms: "
        "epsilon, epsilon_linf, inverse_condition, isotropy, volume"
    )
    epsilon_solver: Literal["expanding_polytope", "qhull"] = Field(
        "expanding_polytope",
        description="epsilon from the nearest facet only (certified exact) or qhull's full hull",
    )

    @model_validator(mode="before")
    @classmethod
    def _terms_kind(cls, data: Any) -> Any:
        if isinstance(data, dict) and data.get("terms") is not None:
            if data.get("kind", "terms") != "terms":
                raise ValueError(
                    f"objective.terms goes with kind: terms, not kind: {data['kind']}"
                )
            return {**data, "kind": "terms"}
        return data

    @model_validator(mode="after")
    def _valid(self) -> ObjectiveConfig:
        try:
            self.build()  # unknown term names, unbounded weights: reported with the config's
        except PinograspError as exc:  # other problems, naming the key
            raise ValueError(str(exc)) from exc
        return self

    def build(self):
        """The :class:`~pinograsp.objectives.Objective` this section describes."""
        from .objectives import Objective

        if self.kind == "terms":
            if not self.terms:
                raise ConfigError("objective kind 'terms' needs objective.terms {name: weight}")
            return Objective.from_terms(self.terms)
        return Objective(self.kind, self.rho_weight, self.isotropy_weight)


class FeasibilityConfig(ConfigSection):
    """What makes a grasp feasible (``docs/evaluation.md``)."""

    contact_tolerance: float = Field(_TOL.contact, ge=0, description="[m]")
    penetration_tolerance: float = Field(
        _TOL.penetration, ge=0, description="[m] depth allowed to the fingertip's own link (all links "
        "when link_clearance is null)"
    )
    link_clearance: float | None = Field(
        _TOL.link_clearance, description="[m] least gap of the palm and every link but the fingertip's own; "
        "null: those too may penetrate by penetration_tolerance (the paper configs)"
    )
    finger_collisions: bool = _TOL.check_finger_collisions
    force_closure_tolerance: float = Field(
        _TOL.force_closure, ge=0, description="force closure: epsilon > this times the largest wrench norm"
    )
    squeeze: bool = Field(
        True, description="a balancing squeeze (squeeze section) must exist within the limits"
    )
    check_unreachable: bool = Field(
        _TOL.check_unreachable, description="score a candidate with an unreachable finger by its "
        "reach shortfall plus every other check's violation at the IK's closest configuration "
        "(false: by the shortfall alone); infeasible scores only (docs/evaluation.md)"
    )
    grade_force_closure: bool = Field(
        _TOL.grade_force_closure, description="an infeasible candidate's score also falls by the "
        "origin's distance to its wrench hull (false: every candidate lacking only force closure "
        "scores floor - 1); infeasible scores only (docs/evaluation.md)"
    )


class SqueezeConfig(ConfigSection):
    """The hand's servos and the computed squeeze (``docs/validation.md``)."""

    stiffness: float | dict[str, float] = Field(
        _SCENE.stiffness, description="[N m/rad] servo stiffness of every joint, or joint name -> value"
    )
    default_stiffness: float = Field(
        _SCENE.default_stiffness, gt=0, description="[N m/rad] of joints a stiffness mapping does not name"
    )
    normal_force: float = Field(_SQUEEZE.normal_force, gt=0, description="[N] least normal force of each finger")
    cone_margin: float = Field(_SQUEEZE.cone_margin, ge=0, lt=1, description="forces inside mu (1 - margin)")
    pregrasp_clearance: float = Field(_SQUEEZE.pregrasp_clearance, gt=0, description="[m] open fingers' clearance")
    resist_test_loads: bool = Field(
        True, description="the squeeze keeps the contacts in their cones under the validation's "
        "test forces (validation.force_scale x weight along +-x, +-y, +-z)"
    )
    max_rotation_deg: float = Field(
        _SQUEEZE.max_rotation_deg, gt=0, description="[deg] most a test force may turn the object (quasi-static)"
    )

    @model_validator(mode="after")
    def _positive(self) -> SqueezeConfig:
        values = self.stiffness.values() if isinstance(self.stiffness, dict) else [self.stiffness]
        if not all(v > 0 for v in values):
            raise ValueError("squeeze.stiffness values must be > 0 [N m/rad]")
        return self


class ValidationConfig(ConfigSection):
    """The MuJoCo validation of the final grasp (``docs/validation.md``)."""

    enabled: bool = True
    object_mass: float = Field(_SCENE.object_mass, gt=0, description="[kg]")
    friction: float | None = Field(None, ge=0, description="null: contact.mu")
    damping_ratio: float = Field(_SCENE.damping_ratio, ge=0, description="servo kv = ratio * kp")
    timestep: float = Field(_SCENE.timestep, gt=0, description="[s]")
    contact_solref: tuple[float, float] = Field(
        _SCENE.contact_solref, description="MuJoCo solref of hand-object contacts (time constant [s], "
        "damping ratio): stiff, as for rigid fingertips and objects, and overdamped (critical "
        "damping lets 50 N contacts chatter between 0 and 58 N; docs/validation.md)"
    )
    contact_solimp: tuple[float, float, float] = Field(
        _SCENE.contact_solimp, description="MuJoCo solimp (d0, dwidth, width [m]) of those"
    )
    decomposition: Literal["auto", "coacd", "hull"] = "auto"
    decomposition_threshold: float = Field(COACD_THRESHOLD, gt=0, description="CoACD concavity")
    force_scale: float = Field(_PROTOCOL.force_scale, ge=0, description="external force / object weight")
    translation_threshold: float = Field(_PROTOCOL.translation_threshold, gt=0, description="[m]")
    rotation_threshold: float = Field(_PROTOCOL.rotation_threshold, gt=0, description="[deg]")
    approach_time: float = Field(_PROTOCOL.approach_time, gt=0, description="[s] pre-grasp -> grasp")
    squeeze_time: float = Field(_PROTOCOL.squeeze_time, gt=0, description="[s] grasp -> squeeze")
    settle_time: float = Field(_PROTOCOL.settle_time, ge=0, description="[s]")
    force_time: float = Field(_PROTOCOL.force_time, gt=0, description="[s] each external-force test")
    candidates: int = Field(
        5, ge=1, description="simulate the best this many distinct final candidates; keep the "
        "best that holds"
    )


class SeedGraspConfig(ConfigSection):
    """The seed grasp's search (``pinograsp.seed``)."""

    method: Literal["approach", "census", "contacts_first", "random", "given"] = Field(
        SEED_DEFAULTS["method"], description="approach: palm along a surface normal, fingers "
        "closed until they touch; census: the best hand-free grasp of census_poses random palm "
        "poses (pinograsp.census), the approach seed its fallback; contacts_first: the best "
        "hand-free contact sets, a palm fitted to reach them (pinograsp.contacts_first), the "
        "approach seed its fallback; random: the paper's trial and error; given: the grasp in "
        "seed_grasp.start (pinograsp.start_grasp)"
    )
    max_poses: int = Field(SEED_DEFAULTS["max_poses"], ge=1)
    census_poses: int = Field(SEED_DEFAULTS["census_poses"], ge=1, description="census: palm "
                              "poses drawn")
    contact_sets: int = Field(SEED_DEFAULTS["contact_sets"], ge=1, description="contacts_first: "
                              "hand-free contact sets (pinograsp.hand_free)")
    assignments: int = Field(SEED_DEFAULTS["assignments"], ge=1, description="contacts_first: "
                             "finger assignments of each set given a full palm fit")
    hand_free_evaluations: int = Field(
        SEED_DEFAULTS["hand_free_evaluations"], ge=1, description="contacts_first: hand-free "
        "epsilon evaluations of each contact set's climb"
    )
    hand_free_samples: int = Field(
        SEED_DEFAULTS["hand_free_samples"], ge=1, description="contacts_first: random contact "
        "sets the hand-free search starts from"
    )
    hand_free_climbs: int = Field(
        SEED_DEFAULTS["hand_free_climbs"], ge=0, description="contacts_first: 0: the "
        "contact_sets best samples are climbed (hand_free_evaluations each, first step "
        "hand_free_sigma); else this many best samples are first climbed briefly "
        "(hand_free_climb_evaluations each), then the contact_sets best of those"
    )
    hand_free_climb_evaluations: int = Field(
        SEED_DEFAULTS["hand_free_climb_evaluations"], ge=1, description="contacts_first: "
        "hand-free evaluations of each brief climb (hand_free_climbs)"
    )
    hand_free_sigma: float = Field(
        SEED_DEFAULTS["hand_free_sigma"], gt=0, le=1, description="contacts_first: first step "
        "of the contact sets' last climbs, a fraction of the chart's box"
    )
    hand_free_patches: float | None = Field(
        SEED_DEFAULTS["hand_free_patches"], gt=0, lt=180, description="contacts_first: [deg] "
        "the contact sets' last climbs keep each contact on the smooth patch it starts on (a "
        "step across an edge sharper than this puts it on the edge; pinograsp.surface_patches; "
        "null: contacts move freely)"
    )
    hand_free_polished: int | None = Field(
        SEED_DEFAULTS["hand_free_polished"], ge=1, description="contacts_first: the brief "
        "climbs' best this many are polished (hand_free_evaluations each) and the contact_sets "
        "best of them fitted (null: contact_sets; a brief climb's epsilon ranks poorly what "
        "its polish reaches, docs/best_known.md \"Session 20\")"
    )
    fit_evaluations: int = Field(
        SEED_DEFAULTS["fit_evaluations"], ge=1, description="contacts_first: cost evaluations of "
        "each of a palm fit's two climbs"
    )
    fit_prefits: int | None = Field(
        SEED_DEFAULTS["fit_prefits"], ge=1, description="contacts_first: the best-screened "
        "finger assignments of a contact set fitted briefly first, the assignments of least "
        "brief-fit cost fitted again (pinograsp.contacts_first); null: the screen alone chooses"
    )
    fit_prefit_evaluations: int = Field(
        SEED_DEFAULTS["fit_prefit_evaluations"], ge=1, description="contacts_first: cost "
        "evaluations of each brief fit (fit_prefits)"
    )
    fit_tips: bool = Field(
        SEED_DEFAULTS["fit_tips"], description="contacts_first: the palm fits' link cost also "
        "keeps the fingertips and the distal links' outer halves off other fingers "
        "(pinograsp.palm_fit)"
    )
    fit_mirrors: bool = Field(
        SEED_DEFAULTS["fit_mirrors"], description="contacts_first: each contact set's mirror "
        "image through a principal plane of the object (pinograsp.mirrors), where its hand-free "
        "epsilon stays within 1 %, competes with it for the palm fits: the screen and the brief "
        "fits choose the chirality with the finger assignment"
    )
    fit_mirror_climb: int = Field(
        SEED_DEFAULTS["fit_mirror_climb"], ge=0, description="contacts_first, fit_mirrors: "
        "where no mirror image keeps the set's epsilon (an asymmetric object), its best image "
        "is climbed hand-free for this many evaluations and competes if it regains 99 % of the "
        "set's epsilon (pinograsp.mirrors); 0: no climb"
    )
    near_feasible: float | None = Field(
        SEED_DEFAULTS["near_feasible"], ge=0, description="contacts_first: [m] the start is "
        "the candidate of the largest hand-free epsilon among those feasible or infeasible by at "
        "most this in all (its set's best-scored); null: the best-scored candidate"
    )
    near_valid: bool = Field(
        SEED_DEFAULTS["near_valid"], description="contacts_first with near_feasible: a "
        "candidate that passes every geometric check (violation 0) and fails only the squeeze "
        "or force closure counts as near too"
    )
    rival: bool = Field(
        SEED_DEFAULTS["rival"], description="contacts_first: the start the other rule chooses "
        "(the strongest set's among the geometrically valid candidates, as near_feasible 0 with "
        "near_valid, when the start is the best-scored candidate; else the best-scored) is a "
        "rival start when it differs: the cmaes search races the two (optimizer.race_share) "
        "and gives the better the rest of the budget"
    )
    rival_sets: int = Field(
        SEED_DEFAULTS["rival_sets"], ge=0, description="contacts_first: the best-scored "
        "candidates of this many other contact sets (the sharpest first) are rival starts: the "
        "cmaes search races them with the start (optimizer.race_share split equally) and gives "
        "the best the rest of the budget; 0: none"
    )
    draws: int = Field(
        SEED_DEFAULTS["draws"], ge=1, description="contacts_first: independent hand-free "
        "searches, each with its contact_sets fitted; the start is chosen among all their "
        "candidates (the seed stage takes this many times as long)"
    )
    repairable_violation: float | None = Field(
        SEED_DEFAULTS["repairable_violation"], gt=0, description="contacts_first: [m] the "
        "largest total violation of an infeasible best candidate that is still the start (the "
        "search repairs it, the approach seed its fallback); null: any"
    )
    alternatives: int = Field(
        SEED_DEFAULTS["alternatives"], ge=0, description="contacts_first: further candidates "
        "(other contact sets or finger assignments) an infeasible start's search starts again "
        "from, one after the other while nothing is feasible (optimizer.fallback_after "
        "evaluations each), before the approach seed"
    )
    samples_per_pose: int = Field(SEED_DEFAULTS["samples_per_pose"], ge=1)
    combinations_per_pose: int = Field(SEED_DEFAULTS["combinations_per_pose"], ge=1)
    start: str | None = Field(
        None, description="given: a run's result.json or a best-known reference file (relative "
        "paths: to the current directory, then to the configuration's)"
    )
    start_grasp: str | int | None = Field(
        None, description="given: which of the file's grasps: final (default), initial or a "
        "rank 1, 2, ... of its distinct grasps (output.grasps) of a result.json, feasible "
        "(default) or holds of a best-known reference"
    )

    @model_validator(mode="after")
    def _start_given(self) -> SeedGraspConfig:
        if self.method == "given" and self.start is None:
            raise ValueError("seed_grasp.method given needs seed_grasp.start (a file)")
        if self.method != "given" and (self.start is not None or self.start_grasp is not None):
            raise ValueError(
                f"seed_grasp.start and start_grasp are read only by method given, not "
                f"{self.method}"
            )
        if self.rival and self.method != "contacts_first":
            raise ValueError(
                f"seed_grasp.rival is a contacts_first start's rival; method {self.method} has "
                "none (set seed_grasp.method: contacts_first or rival: false)"
            )
        if self.rival_sets and self.method != "contacts_first":
            raise ValueError(
                f"seed_grasp.rival_sets races a contacts_first start's other contact sets; "
                f"method {self.method} has none (set seed_grasp.method: contacts_first or "
                "rival_sets: 0)"
            )
        if self.draws > 1 and self.method != "contacts_first":
            raise ValueError(
                f"seed_grasp.draws repeats a contacts_first start's hand-free search; method "
                f"{self.method} has none (set seed_grasp.method: contacts_first or draws: 1)"
            )
        if self.rival_sets and self.rival:
            raise ValueError(
                "seed_grasp.rival and rival_sets both choose the rival starts: set one of them "
                "(rival: false or rival_sets: 0)"
            )
        if self.near_valid and self.near_feasible is None:
            raise ValueError(
                "seed_grasp.near_valid widens near_feasible's rule, which is off (null): set "
                "seed_grasp.near_feasible too (0: feasible or passing every geometric check)"
            )
        return self


class OptimizerConfig(ConfigSection):
    method: str = Field(
        "pso",
        description="pso; pswarm (PSO + poll step); hybrid (PSO, then IPOPT from the best "
        "distinct particles); pswarm_hybrid (PSwarm, then IPOPT); memetic (PSO with IPOPT on "
        "the leader whenever an iteration does not improve it, every refine_interval at most); "
        "the registry: pinograsp.methods.METHODS",
    )
    max_evaluations: int = Field(_PSO.max_evaluations, ge=1)
    swarm_size: int = Field(_PSO.swarm_size, ge=2)
    c1: float = Field(_PSO.c1, ge=0, description="cognitive coefficient")
    c2: float = Field(_PSO.c2, ge=0, description="social coefficient")
    inertia_start: float = Field(_PSO.inertia_start, ge=0)
    inertia_end: float = Field(_PSO.inertia_end, ge=0)
    velocity_clamp: float = Field(_PSO.velocity_clamp, gt=0)
    palm_range: float | None = Field(None, gt=0, description="[m]; null: max radius + reach")
    cma_sigma: float = Field(
        0.02, gt=0, le=1, description="cmaes: initial step size (fraction of the box)"
    )
    palm_coordinates: Literal["object", "grasp_centre"] = Field(
        "object",
        description="cmaes, cmaes_race, cmaes_hybrid: what the search moves the palm in: the "
        "candidate's object frame, or grasp_centre (the palm relative to the contacts' "
        "fingertip centroid, a rotation turning the hand about its fingertips; "
        "pinograsp.methods.coordinates)",
    )
    palm_offset_range: float = Field(
        0.1, gt=0, description="grasp_centre: [m] half-size of the palm offset's cube"
    )
    palm_polish: int = Field(
        0, ge=0, description="cmaes: the last this many evaluations search the palm pose of "
        "the best feasible grasp, its contacts kept (pinograsp.methods.palm_polish; 0: none)"
    )
    palm_repair: int = Field(
        0, ge=0, description="cmaes: an infeasible start's palm pose is searched alone, its "
        "contacts kept, for at most this many evaluations until the grasp is feasible, before "
        "the search from it (and from each fallback seed; pinograsp.methods.palm_repair; 0: none)"
    )
    palm_repair_all: bool = Field(
        False, description="cmaes with palm_repair: an infeasible start's fallback seeds (all "
        "but the last, the approach seed) are palm-repaired too, and the search starts from "
        "the best feasible grasp any repair found"
    )
    contact_patches: float | None = Field(
        None, gt=0, lt=180, description="cmaes: [deg] each contact is kept on the smooth patch "
        "(faces joined across edges of a dihedral angle below this) its run starts on; a step "
        "the chart maps across a sharper edge puts the contact on the edge instead "
        "(pinograsp.surface_patches; null: contacts move freely)"
    )
    fallback_after: int = Field(
        4000, ge=1, description="cmaes: with fallback seeds (seed_grasp.method census or "
        "contacts_first), start again from the next when no candidate is feasible after this "
        "many evaluations of the current one (its palm repair's not counted)"
    )
    race_starts: int = Field(
        2, ge=2, description="cmaes_race: CMA-ES searches from distinct seed grasps"
    )
    race_share: float = Field(
        0.6, gt=0, lt=1, description="cmaes_race, and cmaes with a rival start "
        "(seed_grasp.rival): share of the budget split among the searches before the best one "
        "gets the rest"
    )
    poll_alpha_start: float = Field(_POLL.alpha_start, gt=0, description="pswarm: first poll step (fraction)")
    poll_expand: float = Field(_POLL.expand, ge=1)
    poll_contract: float = Field(_POLL.contract, gt=0, lt=1)
    refine_starts: int = Field(3, ge=1, description="hybrid: distinct particles refined by IPOPT")
    refine_rounds: int = Field(_REFINE.rounds, ge=1, description="hybrid: NLP rounds per refinement")
    refine_facets: int = Field(_REFINE.facets, ge=1, description="hybrid: facet slots of the epsilon surrogate")
    refine_max_iterations: int = Field(_REFINE.max_iterations, ge=1, description="hybrid: IPOPT iterations a solve")
    refine_trust_radius: float = Field(
        _REFINE.trust_radius, gt=0, description="hybrid: [m] fingertip move a round"
    )
    refine_surface_model: Literal["quadric", "plane"] = Field(
        _REFINE.surface_model, description="hybrid: local surface model at each contact"
    )
    refine_epsilon_model: Literal["facet_planes", "support"] = Field(
        _REFINE.epsilon_model, description="hybrid: how the surrogate follows epsilon"
    )
    refine_hessian: Literal["limited-memory", "exact"] = Field(
        _REFINE.hessian, description="hybrid: IPOPT's Hessian"
    )
    refine_interval: int = Field(
        1000, ge=1, description="memetic: evaluations between two refinements at least"
    )

    @model_validator(mode="after")
    def _method_and_budget(self) -> OptimizerConfig:
        from .methods import check_budget

        try:
            check_budget(self)  # an unknown method (listing the methods), too small a budget
        except PinograspError as exc:
            raise ValueError(str(exc)) from exc
        return self


class OutputConfig(ConfigSection):
    """What a run writes besides result.json and history.csv (``pinograsp.outputs``)."""

    figures: bool = Field(True, description="grasp_initial.png, grasp_final.png, convergence.png")
    grasps: int = Field(
        1, ge=1, description="the run's best distinct feasible grasps to keep (ranked, each "
        "evaluated, planned and validated) in result.json's grasps and in grasps.json; 1: the "
        "final grasp only"
    )
    grasp_search: int = Field(
        1500, ge=0, description="with grasps > 1: when the search kept fewer distinct feasible "
        "grasps, each missing one is searched (the run's optimizer with this many exact "
        "evaluations, no palm polish) from the next of the seed stage's other candidates "
        "(contacts_first: other contact sets or finger assignments), after and apart from the "
        "run's own budget, which it does not change; 0: none"
    )
    export: list[str] = Field(
        ["json"], description="grasp exports: json (grasps.json), glb / obj (the posed hand "
        "and object as grasp_final.glb / .obj)"
    )

    @model_validator(mode="after")
    def _known_writers(self) -> OutputConfig:
        from .outputs import WRITERS

        exports = sorted(n for n in WRITERS if n != "figures")
        for name in self.export:
            if name not in exports:
                raise ValueError(
                    f"unknown output.export entry {name!r}; available: {', '.join(exports)}"
                )
        return self


class RunConfig(ConfigSection):
    name: str = "run"
    seed: int = Field(0, ge=0, description="the random generator's seed")
    threads: int = Field(2, ge=1, description="threads for epsilon (its batch or the hulls)")
    workers: int | None = Field(
        None,
        ge=1,
        description="processes that score a run's batches (None: two, or one on a one-core "
        "machine; one inside a study, which runs runs side by side); the results do not depend "
        "on it (docs/performance.md)",
    )
    hand: HandConfig = HandConfig(name="dlr_hit2")
    object: ObjectConfig = ObjectConfig(name="parallelepiped")
    chart: ChartConfig = ChartConfig()
    contact: ContactConfig = ContactConfig()
    objective: ObjectiveConfig = ObjectiveConfig()
    feasibility: FeasibilityConfig = FeasibilityConfig()
    seed_grasp: SeedGraspConfig = SeedGraspConfig()
    optimizer: OptimizerConfig = OptimizerConfig()
    squeeze: SqueezeConfig = SqueezeConfig()
    validation: ValidationConfig = ValidationConfig()
    output: OutputConfig = OutputConfig()

    @model_validator(mode="after")
    def _refinable(self) -> RunConfig:
        from .methods import get_method

        if get_method(self.optimizer.method).refines:
            from .refinement import check_refinable

            try:
                check_refinable(self.objective.build())
            except PinograspError as exc:
                raise ValueError(str(exc)) from exc
        racing = "rival" if self.seed_grasp.rival else "rival_sets" if (
            self.seed_grasp.rival_sets) else None
        if racing and self.optimizer.method != "cmaes":
            raise ValueError(
                f"seed_grasp.{racing} needs optimizer.method cmaes, which races the starts; "
                f"{self.optimizer.method} would ignore the rival"
            )
        if self.output.grasps > 1 and self.output.grasp_search > 0:
            from .methods import check_budget

            search = self.optimizer.model_copy(
                update={"max_evaluations": self.output.grasp_search, "palm_polish": 0}
            )
            try:
                check_budget(search)
            except PinograspError as exc:
                raise ValueError(
                    f"output.grasp_search = {self.output.grasp_search} is too small for the "
                    f"further grasps' searches: {exc}"
                ) from exc
        if racing and self.optimizer.palm_polish > 0:
            raise ValueError(
                f"seed_grasp.{racing} with optimizer.palm_polish is not built: the race of the "
                "starts does not polish its leader (set one of them off)"
            )
        return self


def check_keys(
    data: Any, model: type[BaseModel], path: str = "", top: str = "the run configuration"
) -> None:
    """Reject unknown keys with their path and the valid keys (before pydantic's own checks)."""
    if not isinstance(data, dict):
        return
    fields = model.model_fields
    where = f"'{path}'" if path else top
    for key, value in data.items():
        if key not in fields:
            raise ConfigError(
                f"unknown key {key!r} in {where}; valid keys: {', '.join(sorted(fields))}"
            )
        annotation = fields[key].annotation
        if isinstance(annotation, type) and issubclass(annotation, BaseModel):
            check_keys(value, annotation, f"{path}.{key}" if path else key, top)


def set_override(data: dict, assignment: str) -> None:
    """Apply one ``a.b.c=value`` override to a raw config dict (value parsed as YAML).

    Setting ``object.path`` drops ``object.name`` (and the reverse), setting ``hand.urdf`` or
    ``hand.metadata`` drops ``hand.name`` (and the reverse), so that ``--set object.path=mug.stl``
    works on a configuration that names a built-in object; setting ``objective.terms`` drops
    ``objective.kind`` (terms imply kind ``terms``).
    """
    if "=" not in assignment:
        raise ConfigError(f"--set expects key.path=value, got {assignment!r}")
    path, text = assignment.split("=", 1)
    try:
        value = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise ConfigError(f"--set {path}: cannot parse {text!r} as YAML: {exc}") from exc
    keys = path.strip().split(".")
    node = data
    for key in keys[:-1]:
        node = node.setdefault(key, {})
        if not isinstance(node, dict):
            raise ConfigError(f"--set {path}: {key!r} is not a section")
    node[keys[-1]] = value
    # an override of one source of the hand or the object replaces the other source
    exclusive = {
        ("object", "path"): ("name",),
        ("object", "name"): ("path",),
        ("hand", "urdf"): ("name",),
        ("hand", "metadata"): ("name",),
        ("hand", "name"): ("urdf", "metadata"),
        ("objective", "terms"): ("kind",),  # terms imply kind: terms
    }
    if len(keys) == 2 and tuple(keys) in exclusive and value is not None:
        for other in exclusive[tuple(keys)]:
            node.pop(other, None)


def read_yaml(path: str | Path) -> dict:
    path = Path(path)
    if not path.is_file():
        raise MissingFileError("configuration file", path)
    try:
        data = yaml.safe_load(path.read_text()) or {}
    except yaml.YAMLError as exc:
        raise ConfigError(f"cannot parse {path}: {exc}") from exc
    if not isinstance(data, dict):
        raise ConfigError(f"{path} must hold a mapping at the top level")
    return data


def validate_run_config(data: dict) -> RunConfig:
    """Raw dict -> :class:`RunConfig` with defaults, or :class:`ConfigError` naming the problem."""
    check_keys(data, RunConfig)
    try:
        return RunConfig.model_validate(data)
    except ValidationError as exc:
        raise ConfigError("invalid configuration: " + validation_problems(exc)) from exc


def validation_problems(exc: ValidationError, prefix: str = "") -> str:
    """pydantic's errors as ``key.path: message; ...`` (no URLs, no input dumps)."""
    problems = []
    for err in exc.errors():
        loc = ".".join(str(p) for p in (prefix.split(".") if prefix else []) + list(err["loc"]))
        msg = err["msg"].removeprefix("Value error, ")
        problems.append(f"{loc}: {msg}" if loc else msg)
    return "; ".join(problems)


def load_run_config(
    path: str | Path | None = None, overrides: list[str] | None = None
) -> tuple[RunConfig, Path]:
    """Read, override and validate a run configuration; returns it and its directory."""
    data = read_yaml(path) if path is not None else {}
    for assignment in overrides or []:
        set_override(data, assignment)
    base = Path(path).resolve().parent if path is not None else Path.cwd()
    return validate_run_config(data), base
