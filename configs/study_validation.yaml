# Do the default configuration's final grasps hold? The default run (DLR/HIT II, default chart and
# objective, PSO, 10,000 evaluations, the stricter feasibility: link clearance, a balancing squeeze
# that resists the test loads) on both built-in objects over ten seeds; every final grasp is
# validated in MuJoCo (best of five distinct candidates).
#   pinograsp study configs/study_validation.yaml --out runs/study_validation
# Results: docs/validation.md.
name: study_validation
base:  # configs/default.yaml, without figures, one hull thread per worker
  hand: {name: dlr_hit2}
  chart: {kind: auto}
  contact: {mu: 0.4, num_edges: 8, torque_scale: null}
  objective: {kind: weighted, rho_weight: 1.0, isotropy_weight: 0.1}
  optimizer: {method: pso, max_evaluations: 10000, swarm_size: 42}
  output: {figures: false}
  threads: 1
  seed_grasp: {method: random}  # as when its results were produced
methods: [pso]
objects: [parallelepiped, duck]
hands: [dlr_hit2]
seeds: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]
workers: 2
executor: {kind: local}
