# The paper's disc chart against the default chart (auto: direction where the object is
# star-shaped about its COM, else projection) at the same 10,000 exact evaluations (issue 13):
# the default configuration with chart.kind disc, the paper's PSO and the default CMA-ES, seeds
# 100-109, each final grasp validated in MuJoCo. The default-chart runs of the same seeds are
# configs/study_search20.yaml's; tools/compare_studies.py pairs the two.
#   pinograsp study configs/study_chart_disc.yaml --out runs/study_chart_disc
# Results: docs/paper_reproduction.md.
name: study_chart_disc
base:
  chart: {kind: disc}
  optimizer: {max_evaluations: 10000, swarm_size: 42}
  output: {figures: false}
  threads: 1
methods: [pso, cmaes]
objects: [parallelepiped, duck]
hands: [dlr_hit2]
seeds: [100, 101, 102, 103, 104, 105, 106, 107, 108, 109]
workers: 2
executor: {kind: local}
