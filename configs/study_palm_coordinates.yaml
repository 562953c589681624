# The default method (cmaes) over the 20 seeds of configs/study_seed_screen.yaml with the palm
# moved in grasp-centred coordinates (optimizer.palm_coordinates: grasp_centre,
# pinograsp/methods/coordinates.py) instead of the object frame; paired with a rerun of
# configs/study_seed_screen.yaml by the same code:
#   pinograsp study configs/study_palm_coordinates.yaml --out runs/study_palm_coordinates
#   pinograsp study configs/study_seed_screen.yaml --out runs/study_seed_screen
#   python tools/compare_studies.py runs/study_palm_coordinates/runs.csv \
#       runs/study_seed_screen/runs.csv --method-a cmaes --method-b cmaes
# Results: docs/best_known.md (palm coordinates).
name: study_palm_coordinates
base:
  optimizer: {max_evaluations: 10000, swarm_size: 42, palm_coordinates: grasp_centre}
  output: {figures: false}
  threads: 1
methods: [cmaes]
objects: [parallelepiped, duck]
hands: [dlr_hit2]
seeds: [100, 101, 102, 103, 104, 105, 106, 107, 108, 109,
        110, 111, 112, 113, 114, 115, 116, 117, 118, 119]
workers: 2
executor: {kind: local}
