# Session 15: an infeasible start's palm pose searched alone first (optimizer.palm_repair: 800,
# pinograsp/methods/palm_repair.py), its contacts and so their epsilon kept; otherwise the
# session-14 default (configs/study_hand_free_climbs.yaml). Over the same 20 seeds, paired with it:
#   pinograsp study configs/study_palm_repair.yaml --out runs/study_palm_repair
#   python tools/compare_studies.py runs/study_palm_repair/runs.csv \
#       runs/study_hand_free_climbs/runs.csv --method-a cmaes --method-b cmaes
# Results: docs/best_known.md ("Session 15").
name: study_palm_repair
base:
  optimizer: {max_evaluations: 10000, swarm_size: 42, palm_coordinates: grasp_centre,
              cma_sigma: 0.005, fallback_after: 1500, palm_repair: 800}
  seed_grasp: {method: contacts_first}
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
