# The search methods against the best-known reference (issue 13): the default configuration with
# the paper's PSO, the memetic method and CMA-ES (cma, IPOP restarts), 10,000 exact evaluations,
# seeds outside the reference's, each final grasp validated in MuJoCo.
#   pinograsp study configs/study_search.yaml --out runs/study_search
# Results: docs/best_known.md.
name: study_search
base:
  optimizer: {max_evaluations: 10000, swarm_size: 42}
  output: {figures: false}
  threads: 1
methods: [pso, memetic, cmaes]
objects: [parallelepiped, duck]
hands: [dlr_hit2]
seeds: [100, 101, 102, 103, 104, 105, 106, 107, 108, 109]
workers: 2
executor: {kind: local}
