# Session 15: configs/study_palm_repair.yaml (optimizer.palm_repair: 800) with a longer, wider
# last climb of the hand-free search (seed_grasp.hand_free_evaluations 3000, hand_free_sigma 0.02
# where the session-14 default has 1000 and 0.01; tools/hand_free_search.py, seeds 0-3: best set
# epsilon box 0.2943-0.3028 -> 0.3003-0.3051, duck 0.2014-0.2143 -> 0.2002-0.2152). Over the same
# 20 seeds, paired with configs/study_palm_repair.yaml:
#   pinograsp study configs/study_repair_hand_free_polish.yaml --out runs/study_repair_hand_free_polish
#   python tools/compare_studies.py runs/study_repair_hand_free_polish/runs.csv \
#       runs/study_palm_repair/runs.csv --method-a cmaes --method-b cmaes
# Results: docs/best_known.md ("Session 15").
name: study_repair_hand_free_polish
base:
  optimizer: {max_evaluations: 10000, swarm_size: 42, palm_coordinates: grasp_centre,
              cma_sigma: 0.005, fallback_after: 1500, palm_repair: 800}
  seed_grasp: {method: contacts_first, hand_free_evaluations: 3000, hand_free_sigma: 0.02}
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
