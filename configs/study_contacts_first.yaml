# The default method (cmaes, grasp-centred palm, check_unreachable) started from the
# contacts-first start (seed_grasp.method: contacts_first, pinograsp/contacts_first.py: the best
# hand-free contact sets, a palm fitted to reach each, the approach seed its fallback), over the
# 20 seeds of configs/study_check_unreachable.yaml; paired with that study:
#   pinograsp study configs/study_contacts_first.yaml --out runs/study_contacts_first
#   python tools/compare_studies.py runs/study_contacts_first/runs.csv \
#       runs/study_check_unreachable/runs.csv --method-a cmaes --method-b cmaes
# Results: docs/best_known.md (the contacts-first start).
name: study_contacts_first
base:
  optimizer: {max_evaluations: 10000, swarm_size: 42, palm_coordinates: grasp_centre,
              cma_sigma: 0.005}
  # session 13's settings, since changed (docs/best_known.md, session 14)
  seed_grasp: {method: contacts_first, repairable_violation: 0.002, alternatives: 0,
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
