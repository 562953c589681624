# Session 15: the default (configs/default.yaml: palm_repair 800) with more finger assignments
# fitted per contact set and longer fits (seed_grasp.assignments 6, fit_evaluations 1000 where
# the default has 4 and 500): session 13's slower settings found fewer starts the hand cannot
# reach; here they meet the palm repair. Over the same 20 seeds, paired with the default:
#   pinograsp study configs/study_assignments6.yaml --out runs/study_assignments6
#   python tools/compare_studies.py runs/study_assignments6/runs.csv \
#       runs/study_palm_repair/runs.csv --method-a cmaes --method-b cmaes
# Results: docs/best_known.md ("Session 15").
name: study_assignments6
base:
  optimizer: {max_evaluations: 10000, swarm_size: 42, palm_coordinates: grasp_centre,
              cma_sigma: 0.005, fallback_after: 1500, palm_repair: 800}
  seed_grasp: {method: contacts_first, assignments: 6, fit_evaluations: 1000}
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
