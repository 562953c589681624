# The default method (cmaes) over the 20 seeds of configs/study_search20.yaml, after session 7's
# change of the approach seed (closings blocked by links discarded, a polish every 40 approaches):
# what the cheaper seed does to the final grasps and to the grasps that hold.
#   pinograsp study configs/study_seed_screen.yaml --out runs/study_seed_screen
#   python tools/compare_studies.py runs/study_seed_screen/runs.csv runs/study_search20/runs.csv \
#       --method-a cmaes --method-b cmaes
# Results: docs/performance.md (the seed grasp).
name: study_seed_screen
base:
  optimizer: {max_evaluations: 10000, swarm_size: 42}
  output: {figures: false}
  threads: 1
methods: [cmaes]
objects: [parallelepiped, duck]
hands: [dlr_hit2]
seeds: [100, 101, 102, 103, 104, 105, 106, 107, 108, 109,
        110, 111, 112, 113, 114, 115, 116, 117, 118, 119]
workers: 2
executor: {kind: local}
