# Session 27: the default with four hand-free draws (seed_grasp.draws 4): the hand-free search
# and the palm fits of its four sharpest sets done four times, the start rule (the sharpest
# set's candidate among the feasible, geometrically valid or nearly valid ones) choosing among
# all sixteen sets. The first draw is the default's own, so a run that starts from it has the
# default's start (its search draws on after four draws, so another stream).
#   pinograsp study configs/study_draws4.yaml --out runs/study_draws4
#   python tools/compare_studies.py runs/study_draws4/runs.csv \
#       docs/study_near_valid_20um_runs.csv --method-a cmaes --method-b cmaes
# Results (duck seeds 110-119, --set 'objects=[duck]' --set 'seeds=[110, ..., 119]';
# docs/study_draws4_duck_runs.csv, docs/best_known.md "Session 27"): within 5 % of the best known
# 0/10 (the default 0/10 on these seeds); median 0.2193 -> 0.2236, 9 of 10 better, paired median
# +0.0040, Wilcoxon p 0.027; holds 9/10 either way; 523-650 s a run (median 562 s) against the
# default study's 197-393 s (251 s), two at a time. Box seeds 110-113
# (docs/study_draws4_box_runs.csv): 4/4 within 5 % as the default, finals within 0.001 of its.
# Not a default.
name: study_draws4
base:
  optimizer: {max_evaluations: 10000, swarm_size: 42, palm_coordinates: grasp_centre,
              cma_sigma: 0.005, fallback_after: 1500, palm_repair: 800, contact_patches: 60}
  seed_grasp: {method: contacts_first, assignments: 6, fit_evaluations: 1000, hand_free_patches: 60,
               fit_prefits: 24, fit_tips: true,
               hand_free_sigma: 0.03, hand_free_evaluations: 3000, fit_mirrors: true,
               hand_free_samples: 1600, hand_free_climbs: 64, hand_free_polished: 16,
               near_feasible: 2.0e-5, near_valid: true, draws: 4}
  feasibility: {check_unreachable: true}
  output: {figures: false}
  threads: 1
methods: [cmaes]
objects: [duck, parallelepiped]
hands: [dlr_hit2]
seeds: [100, 101, 102, 103, 104, 105, 106, 107, 108, 109,
        110, 111, 112, 113, 114, 115, 116, 117, 118, 119]
workers: 2
executor: {kind: local}
