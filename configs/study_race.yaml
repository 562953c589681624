# CMA-ES from two distinct seed grasps, the budget then given to the better (cmaes_race), against
# the default CMA-ES over the same 20 seeds (configs/study_search20.yaml's cmaes rows): the default
# configuration, 10,000 exact evaluations (the second seed grasp's included), validated.
#   pinograsp study configs/study_race.yaml --out runs/study_race
# Results: docs/best_known.md.
name: study_race
base:
  optimizer: {max_evaluations: 10000, swarm_size: 42}
  output: {figures: false}
  threads: 1
methods: [cmaes_race]
objects: [parallelepiped, duck]
hands: [dlr_hit2]
seeds: [100, 101, 102, 103, 104, 105, 106, 107, 108, 109,
        110, 111, 112, 113, 114, 115, 116, 117, 118, 119]
workers: 2
executor: {kind: local}
