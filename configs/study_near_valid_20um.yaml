# Session 25: the default with the start chosen by its contact set among the candidates that
# are feasible, pass every geometric check (failing only the squeeze or force closure), or miss
# by at most 20 micrometres in all (seed_grasp.near_feasible 2e-5 with near_valid): the starts
# that reach the best known's 5 % on every random stream are the sharpest set's candidates of
# that kind (tools/contact_set_searches.py --streams 5, docs/best_known.md "Session 25").
# Paired with the default on the same seeds:
#   pinograsp study configs/study_near_valid_20um.yaml --out runs/study_near_valid_20um
#   python tools/compare_studies.py runs/study_near_valid_20um/runs.csv \
#       docs/study_hand_free_polished_runs.csv --method-a cmaes --method-b cmaes
# Results (docs/study_near_valid_20um_runs.csv, docs/best_known.md "Session 25"): within 5 % of
# the best known box 17 -> 19 of 20, duck 0 -> 2; medians unchanged (p 0.29, 0.87); holds box
# 18 -> 19, duck 18 -> 17. The default since session 25.
name: study_near_valid_20um
base:
  optimizer: {max_evaluations: 10000, swarm_size: 42, palm_coordinates: grasp_centre,
              cma_sigma: 0.005, fallback_after: 1500, palm_repair: 800, contact_patches: 60}
  seed_grasp: {method: contacts_first, assignments: 6, fit_evaluations: 1000, hand_free_patches: 60,
               fit_prefits: 24, fit_tips: true,
               hand_free_sigma: 0.03, hand_free_evaluations: 3000, fit_mirrors: true,
               hand_free_samples: 1600, hand_free_climbs: 64, hand_free_polished: 16,
               near_feasible: 2.0e-5, near_valid: true}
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
