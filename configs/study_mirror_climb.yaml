# Session 19: configs/study_mirrors.yaml on the duck with its mirror images climbed
# (seed_grasp.fit_mirror_climb: 1500): the duck has no principal plane of symmetry (its images
# keep 10-80 % of a set's epsilon), so each set's best image is climbed hand-free for 1,500
# evaluations and competes in the fits where it regains 99 % of the set's epsilon. Paired with
# the default on the same seeds:
#   pinograsp study configs/study_mirror_climb.yaml --out runs/study_mirror_climb
#   python tools/compare_studies.py runs/study_mirror_climb/runs.csv \
#       docs/study_hand_free_wide_runs.csv --method-a cmaes --method-b cmaes
# Results: docs/best_known.md ("Session 19").
name: study_mirror_climb
base:
  optimizer: {max_evaluations: 10000, swarm_size: 42, palm_coordinates: grasp_centre,
              cma_sigma: 0.005, fallback_after: 1500, palm_repair: 800, contact_patches: 60}
  seed_grasp: {method: contacts_first, assignments: 6, fit_evaluations: 1000, hand_free_patches: 60,
               fit_prefits: 24, fit_tips: true,
               hand_free_sigma: 0.03, hand_free_evaluations: 3000, fit_mirrors: true,
               fit_mirror_climb: 1500}
  feasibility: {check_unreachable: true}
  output: {figures: false}
  threads: 1
methods: [cmaes]
objects: [duck]
hands: [dlr_hit2]
seeds: [100, 101, 102, 103, 104, 105, 106, 107, 108, 109,
        110, 111, 112, 113, 114, 115, 116, 117, 118, 119]
workers: 2
executor: {kind: local}
