# Session 19: the default (configs/study_mirrors.yaml's settings) with six hand-free contact sets
# fitted instead of four (seed_grasp.contact_sets: 6, as configs/study_contact_sets6.yaml on
# session 14's default), on the box: more sets of the reference's family among the starts.
# Paired with the default on the same seeds:
#   pinograsp study configs/study_mirrors_sets6.yaml --out runs/study_mirrors_sets6
#   python tools/compare_studies.py runs/study_mirrors_sets6/runs.csv \
#       docs/study_mirrors_runs.csv --method-a cmaes --method-b cmaes
# Results: docs/best_known.md ("Session 19").
name: study_mirrors_sets6
base:
  optimizer: {max_evaluations: 10000, swarm_size: 42, palm_coordinates: grasp_centre,
              cma_sigma: 0.005, fallback_after: 1500, palm_repair: 800, contact_patches: 60}
  seed_grasp: {method: contacts_first, assignments: 6, fit_evaluations: 1000, hand_free_patches: 60,
               fit_prefits: 24, fit_tips: true,
               hand_free_sigma: 0.03, hand_free_evaluations: 3000, fit_mirrors: true,
               contact_sets: 6}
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
