# Session 20: configs/study_hand_free_polished.yaml at half its hand-free cost (800 samples, 32
# brief climbs, the 8 best polished, the 4 best of those fitted), on the box; paired with the
# session-20 default's runs of the same seeds:
#   pinograsp study configs/study_hand_free_polished8.yaml --out runs/study_hand_free_polished8
#   python tools/compare_studies.py runs/study_hand_free_polished8/runs.csv \
#       docs/study_hand_free_polished_runs.csv --method-a cmaes --method-b cmaes
# Results: docs/best_known.md ("Session 20").
name: study_hand_free_polished8
base:
  optimizer: {max_evaluations: 10000, swarm_size: 42, palm_coordinates: grasp_centre,
              cma_sigma: 0.005, fallback_after: 1500, palm_repair: 800, contact_patches: 60}
  seed_grasp: {method: contacts_first, assignments: 6, fit_evaluations: 1000, hand_free_patches: 60,
               fit_prefits: 24, fit_tips: true,
               hand_free_sigma: 0.03, hand_free_evaluations: 3000, fit_mirrors: true,
               hand_free_samples: 800, hand_free_climbs: 32, hand_free_polished: 8}
  feasibility: {check_unreachable: true}
  output: {figures: false}
  threads: 1
methods: [cmaes]
objects: [parallelepiped]
hands: [dlr_hit2]
seeds: [100, 101, 102, 103, 104, 105, 106, 107, 108, 109,
        110, 111, 112, 113, 114, 115, 116, 117, 118, 119]
workers: 2
executor: {kind: local}
