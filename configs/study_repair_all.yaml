# Session 15: palm repairs raced (optimizer.palm_repair: 500, palm_repair_all: true): an
# infeasible start and its three alternatives (seed_grasp.alternatives: 3) each get their palm
# pose searched alone, and the search starts from the best feasible grasp any repair found
# (pinograsp/methods/cmaes.py). Otherwise configs/study_palm_repair.yaml. Paired with it and with
# the session-14 default over the same 20 seeds:
#   pinograsp study configs/study_repair_all.yaml --out runs/study_repair_all
#   python tools/compare_studies.py runs/study_repair_all/runs.csv \
#       runs/study_hand_free_climbs/runs.csv --method-a cmaes --method-b cmaes
# Results: docs/best_known.md ("Session 15").
name: study_repair_all
base:
  optimizer: {max_evaluations: 10000, swarm_size: 42, palm_coordinates: grasp_centre,
              cma_sigma: 0.005, fallback_after: 1500, palm_repair: 500, palm_repair_all: true}
  seed_grasp: {method: contacts_first, alternatives: 3}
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
