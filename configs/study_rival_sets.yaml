# Session 24: the default with the other contact sets' best-scored candidates as rival starts
# (seed_grasp.rival_sets: 3, every other set of the four a run fits): the run's start and the
# three rivals get 1,000 evaluations each (optimizer.race_share 0.4), the best then to 10,000 in
# all (pinograsp/methods/race.py). Estimated beforehand with tools/contact_set_searches.py
# (docs/best_known.md, "Session 24"): box 17 -> 19 of 20 within 5 %, duck a draw. Paired with
# the default on the same seeds:
#   pinograsp study configs/study_rival_sets.yaml --out runs/study_rival_sets --set 'objects=[parallelepiped]'
#   python tools/compare_studies.py runs/study_rival_sets/runs.csv \
#       docs/study_hand_free_polished_runs.csv --method-a cmaes --method-b cmaes
name: study_rival_sets
base:
  optimizer: {max_evaluations: 10000, swarm_size: 42, palm_coordinates: grasp_centre,
              cma_sigma: 0.005, fallback_after: 1500, palm_repair: 800, contact_patches: 60,
              race_share: 0.4}
  seed_grasp: {method: contacts_first, assignments: 6, fit_evaluations: 1000, hand_free_patches: 60,
               fit_prefits: 24, fit_tips: true,
               hand_free_sigma: 0.03, hand_free_evaluations: 3000, fit_mirrors: true,
               hand_free_samples: 1600, hand_free_climbs: 64, hand_free_polished: 16,
               rival_sets: 3}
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
