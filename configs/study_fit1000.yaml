# Session 15: which half of configs/study_assignments6.yaml helps: the longer palm fits alone
# (seed_grasp.fit_evaluations 1000, assignments 4 as in the session-14 default). Over the same
# 20 seeds, paired with both:
#   pinograsp study configs/study_fit1000.yaml --out runs/study_fit1000
#   python tools/compare_studies.py runs/study_fit1000/runs.csv \
#       runs/study_assignments6/runs.csv --method-a cmaes --method-b cmaes
# Results: docs/best_known.md ("Session 15").
name: study_fit1000
base:
  optimizer: {max_evaluations: 10000, swarm_size: 42, palm_coordinates: grasp_centre,
              cma_sigma: 0.005, fallback_after: 1500, palm_repair: 800}
  seed_grasp: {method: contacts_first, fit_evaluations: 1000}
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
