# Session 18: the session-18 default (configs/study_hand_free_wide.yaml) with twice the
# hand-free climbs (seed_grasp.hand_free_climbs 16 -> 32: the 32 best of the 400 random contact
# sets climbed 600 hand-free evaluations each before the 4 best are climbed again).
# Over the same 20 seeds, paired:
#   pinograsp study configs/study_hand_free_climbs32.yaml --out runs/study_hand_free_climbs32
#   python tools/compare_studies.py runs/study_hand_free_climbs32/runs.csv \
#       docs/study_hand_free_wide_runs.csv --method-a cmaes --method-b cmaes
# Results: docs/best_known.md ("Session 18").
name: study_hand_free_climbs32
base:
  optimizer: {max_evaluations: 10000, swarm_size: 42, palm_coordinates: grasp_centre,
              cma_sigma: 0.005, fallback_after: 1500, palm_repair: 800, contact_patches: 60}
  seed_grasp: {method: contacts_first, assignments: 6, fit_evaluations: 1000, hand_free_patches: 60,
               fit_prefits: 24, fit_tips: true,
               hand_free_sigma: 0.03, hand_free_evaluations: 3000,
               hand_free_climbs: 32}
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
