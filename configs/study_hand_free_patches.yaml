# Session 16: configs/study_contact_patches.yaml (each contact kept on its smooth patch by the
# search) with the hand-free contact sets' last climbs keeping theirs too
# (seed_grasp.hand_free_patches: 60): on the box the best set's epsilon rises from 0.292-0.303
# to 0.301-0.309 (python tools/hand_free_search.py --set seed_grasp.hand_free_patches=60,
# seeds 0-3). Over the same 20 seeds, paired with the search's patches alone:
#   pinograsp study configs/study_hand_free_patches.yaml --out runs/study_hand_free_patches
#   python tools/compare_studies.py runs/study_hand_free_patches/runs.csv \
#       runs/study_contact_patches/runs.csv --method-a cmaes --method-b cmaes
# Results: docs/best_known.md ("Session 16").
name: study_hand_free_patches
base:
  optimizer: {max_evaluations: 10000, swarm_size: 42, palm_coordinates: grasp_centre,
              cma_sigma: 0.005, fallback_after: 1500, palm_repair: 800, contact_patches: 60}
  seed_grasp: {method: contacts_first, assignments: 6, fit_evaluations: 1000, hand_free_patches: 60}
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
