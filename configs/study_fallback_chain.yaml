# The default (session 14): the contacts-first start taken even when infeasible, and when its
# search finds nothing feasible in 1,500 evaluations (optimizer.fallback_after), a new search
# from the best candidate of another contact set or finger assignment, then another
# (seed_grasp.alternatives: 2), then the approach seed; over the 20 seeds of
# configs/study_contacts_first.yaml; paired with configs/study_infeasible_start.yaml (the runs
# whose first search finds a feasible grasp within 1,500 evaluations are the same, bit for bit):
#   pinograsp study configs/study_fallback_chain.yaml --out runs/study_fallback_chain
#   python tools/compare_studies.py runs/study_fallback_chain/runs.csv \
#       runs/study_contacts_first/runs.csv --method-a cmaes --method-b cmaes
# Results: docs/best_known.md ("Session 14").
name: study_fallback_chain
base:
  optimizer: {max_evaluations: 10000, swarm_size: 42, palm_coordinates: grasp_centre,
              cma_sigma: 0.005, fallback_after: 1500}
  seed_grasp: {method: contacts_first, repairable_violation: null, alternatives: 2,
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
