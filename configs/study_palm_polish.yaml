# Session 14, not kept as the default: configs/study_hand_free_climbs.yaml with the last 1,500 of the
# 10,000 evaluations searching the palm pose of the best grasp, its contacts kept
# (optimizer.palm_polish, pinograsp/methods/palm_polish.py); over the same 20 seeds, paired:
#   pinograsp study configs/study_palm_polish.yaml --out runs/study_palm_polish
#   python tools/compare_studies.py runs/study_palm_polish/runs.csv \
#       runs/study_hand_free_climbs/runs.csv --method-a cmaes --method-b cmaes
# Results: docs/best_known.md ("Session 14").
name: study_palm_polish
base:
  optimizer: {max_evaluations: 10000, swarm_size: 42, palm_coordinates: grasp_centre,
              cma_sigma: 0.005, fallback_after: 1500,
              palm_polish: 1500}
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
