# Session 22: the default with a rival start (seed_grasp.rival): the start the near_valid rule
# would choose (the strongest set's among the candidates that are feasible or pass every
# geometric check, session 21) races the default's best-scored start when they differ, 3,000
# evaluations each (optimizer.race_share 0.6), the better then to 10,000 in all
# (pinograsp/methods/race.py). Paired with the default on the same seeds:
#   pinograsp study configs/study_rival.yaml --out runs/study_rival
#   python tools/compare_studies.py runs/study_rival/runs.csv \
#       docs/study_hand_free_polished_runs.csv --method-a cmaes --method-b cmaes
# Results: docs/best_known.md ("Session 22"), docs/study_rival_runs.csv: duck median 0.2265 ->
# 0.2285 (p 0.50; 7 races, the rival won 2: seed 104 +0.040, 115 +0.010), box 0.3298 -> 0.3297
# (p 0.32; 1 race); holds 17/20 and 19/20 (18/20 and 18/20): not a default.
name: study_rival
base:
  optimizer: {max_evaluations: 10000, swarm_size: 42, palm_coordinates: grasp_centre,
              cma_sigma: 0.005, fallback_after: 1500, palm_repair: 800, contact_patches: 60}
  seed_grasp: {method: contacts_first, assignments: 6, fit_evaluations: 1000, hand_free_patches: 60,
               fit_prefits: 24, fit_tips: true,
               hand_free_sigma: 0.03, hand_free_evaluations: 3000, fit_mirrors: true,
               hand_free_samples: 1600, hand_free_climbs: 64, hand_free_polished: 16,
               rival: true}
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
