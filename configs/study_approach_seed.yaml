# The default configuration (approach-and-close seed) on seeds 0-4 of both objects, each final grasp
# validated in MuJoCo:  pinograsp study configs/study_approach_seed.yaml --out runs/study_approach_seed
# Results: docs/performance.md (the seed grasp).
name: study_approach_seed
base:
  optimizer: {method: pso, max_evaluations: 10000, swarm_size: 42}
  output: {figures: false}
  threads: 1
methods: [pso]
objects: [parallelepiped, duck]
hands: [dlr_hit2]
seeds: [0, 1, 2, 3, 4]
workers: 2
executor: {kind: local}
