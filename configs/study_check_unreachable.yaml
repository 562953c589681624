# The default (cmaes, grasp-centred palm) with feasibility.check_unreachable (the default since
# session 12: an unreachable candidate is scored by every check at the IK's closest
# configuration, docs/evaluation.md) over the 20 seeds of configs/study_palm_coordinates.yaml,
# every run's best grasps validated; paired with that study:
#   pinograsp study configs/study_check_unreachable.yaml --out runs/study_check_unreachable
#   pinograsp study configs/study_palm_coordinates.yaml --out runs/study_palm_coordinates
#   python tools/compare_studies.py runs/study_check_unreachable/runs.csv \
#       runs/study_palm_coordinates/runs.csv --method-a cmaes --method-b cmaes
# Results: docs/best_known.md (session 12), docs/study_check_unreachable_runs.csv.
name: study_check_unreachable
base:
  optimizer: {max_evaluations: 10000, swarm_size: 42, palm_coordinates: grasp_centre}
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
