# Session 17: configs/study_fit_prefits.yaml with the start chosen by its contact set's
# hand-free epsilon among the candidates feasible or infeasible by at most 0.5 mm
# (seed_grasp.near_feasible): on the box the strongest sets' candidates often miss by
# 0.01-0.3 mm while a weaker set's feasible candidate was the start. Over the same 20 seeds, paired:
#   pinograsp study configs/study_near_feasible.yaml --out runs/study_near_feasible
#   python tools/compare_studies.py runs/study_near_feasible/runs.csv \
#       docs/study_fit_prefits_runs.csv --method-a cmaes --method-b cmaes
# Results: docs/best_known.md ("Session 17").
name: study_near_feasible
base:
  optimizer: {max_evaluations: 10000, swarm_size: 42, palm_coordinates: grasp_centre,
              cma_sigma: 0.005, fallback_after: 1500, palm_repair: 800, contact_patches: 60}
  seed_grasp: {method: contacts_first, assignments: 6, fit_evaluations: 1000, hand_free_patches: 60,
               fit_prefits: 24, fit_tips: true, near_feasible: 0.0005}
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
