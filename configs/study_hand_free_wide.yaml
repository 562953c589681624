# Session 18: the session-17 default (configs/study_fit_prefits.yaml) with the hand-free
# contact sets' last climbs wider and longer (seed_grasp.hand_free_sigma 0.01 -> 0.03,
# hand_free_evaluations 1000 -> 3000): the duck's smooth surface has hand-free maxima above
# what the narrow polish finds (from the duck's best-known contacts, epsilon 0.2253 -> 0.2375).
# Over the same 20 seeds, paired:
#   pinograsp study configs/study_hand_free_wide.yaml --out runs/study_hand_free_wide
#   python tools/compare_studies.py runs/study_hand_free_wide/runs.csv \
#       docs/study_fit_prefits_runs.csv --method-a cmaes --method-b cmaes
# Results: docs/best_known.md ("Session 18").
name: study_hand_free_wide
base:
  optimizer: {max_evaluations: 10000, swarm_size: 42, palm_coordinates: grasp_centre,
              cma_sigma: 0.005, fallback_after: 1500, palm_repair: 800, contact_patches: 60}
  seed_grasp: {method: contacts_first, assignments: 6, fit_evaluations: 1000, hand_free_patches: 60,
               fit_prefits: 24, fit_tips: true,
               hand_free_sigma: 0.03, hand_free_evaluations: 3000}
  feasibility: {check_unreachable: true}
  output: {figures: false}
  threads: 1
methods: [cmaes]
objects: [parallelepiped, duck]
hands: [dlr_hit2]
seeds: [100, 101, 102, 103, 104, 105, 106, 107, 108, 109,
        110, 111, 112, 113, 114, 115, 116, 117, 118, 119]
workers: 2
executor: {kind: local}
