# PSO-only against the paper's PSwarm, the hybrids (PSO or PSwarm, then IPOPT from the
# best distinct particles), the memetic PSO (IPOPT on the leader when the swarm stalls) and CMA-ES
# (the default), at equal exact-evaluation budgets, on both built-in objects with the DLR hand,
# under the current default feasibility (squeeze, clearance) and seed grasp (approach), each final
# grasp validated in MuJoCo.
#   pinograsp study configs/study_pso_vs_hybrid.yaml --out runs/study_pso_vs_hybrid
# Results: docs/study_pso_vs_hybrid.md.
name: study_pso_vs_hybrid
base:
  hand: {name: dlr_hit2}
  chart: {kind: auto}
  contact: {mu: 0.4, num_edges: 8, torque_scale: null}
  objective: {kind: weighted, rho_weight: 1.0, isotropy_weight: 0.1}
  optimizer: {max_evaluations: 10000, swarm_size: 42}
  output: {figures: false}
  threads: 1
methods: [pso, pswarm, hybrid, pswarm_hybrid, memetic, cmaes]
objects: [parallelepiped, duck]
hands: [dlr_hit2]
seeds: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]
workers: 2
executor: {kind: local}
