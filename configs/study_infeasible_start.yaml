# The default (session 14): the contacts-first start taken even when its best candidate is
# infeasible by more than session 13's 2 mm (seed_grasp.repairable_violation: null; the search
# repairs it, the approach seed its fallback), over the 20 seeds of
# configs/study_contacts_first.yaml; paired with that study:
#   pinograsp study configs/study_infeasible_start.yaml --out runs/study_infeasible_start
#   python tools/compare_studies.py runs/study_infeasible_start/runs.csv \
#       runs/study_contacts_first/runs.csv --method-a cmaes --method-b cmaes
# Results: docs/best_known.md ("Session 14").
name: study_infeasible_start
base:
  optimizer: {max_evaluations: 10000, swarm_size: 42, palm_coordinates: grasp_centre,
              cma_sigma: 0.005}
  seed_grasp: {method: contacts_first, repairable_violation: null, alternatives: 0,
               hand_free_samples: 200, hand_free_climbs: 0, hand_free_evaluations: 1500,
               hand_free_sigma: 0.1}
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
