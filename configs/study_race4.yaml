# cmaes_race with four starts on 30 % of the budget (750 evaluations each), the best one then given
# the rest, against the default CMA-ES over the 20 seeds of configs/study_seed_screen.yaml (validated).
#   pinograsp study configs/study_race4.yaml --out runs/study_race4
# Results: docs/best_known.md.
name: study_race4
base:
  optimizer: {max_evaluations: 10000, swarm_size: 42, race_starts: 4, race_share: 0.3}
  output: {figures: false}
  threads: 1
methods: [cmaes_race]
objects: [parallelepiped, duck]
hands: [dlr_hit2]
seeds: [100, 101, 102, 103, 104, 105, 106, 107, 108, 109,
        110, 111, 112, 113, 114, 115, 116, 117, 118, 119]
workers: 2
executor: {kind: local}
