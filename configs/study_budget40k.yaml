# The default method (cmaes) over the 20 seeds of configs/study_seed_screen.yaml with four times
# the budget: does a longer search reach the best-known grasp more often? (issue 13: the runs
# never restart within 10,000 evaluations, so the first 10,000 are those of the 10,000-evaluation
# runs and the rest extends them)
#   pinograsp study configs/study_budget40k.yaml --out runs/study_budget40k
# Results: docs/best_known.md (the budget).
name: study_budget40k
base:
  optimizer: {max_evaluations: 40000, swarm_size: 42}
  output: {figures: false}
  threads: 1
methods: [cmaes]
objects: [parallelepiped, duck]
hands: [dlr_hit2]
seeds: [100, 101, 102, 103, 104, 105, 106, 107, 108, 109,
        110, 111, 112, 113, 114, 115, 116, 117, 118, 119]
workers: 2
executor: {kind: local}
