# The best-known reference's search (issue 13): long memetic runs of the default configuration on
# both paper objects, each final grasp validated in MuJoCo.
#   pinograsp study configs/best_known.yaml --out runs/best_known
#   python tools/best_known.py runs/best_known      # stores the best grasps in pinograsp/data/best_known/
# Procedure and figures: docs/best_known.md.
name: best_known
base:
  optimizer: {method: memetic, max_evaluations: 40000, swarm_size: 42}
  output: {figures: false}
  threads: 1
methods: [memetic]
objects: [parallelepiped, duck]
hands: [dlr_hit2]
seeds: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]
workers: 2
executor: {kind: local}
