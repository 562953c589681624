# The default method against the paper's PSO over 20 seeds (issue 13), and CMA-ES followed by
# IPOPT: the default configuration, 10,000 exact evaluations, seeds outside the best-known
# reference's, each final grasp validated in MuJoCo. Seeds 100-109 of pso and cmaes are those of
# configs/study_search.yaml (a copy of that study's directory resumes them).
#   pinograsp study configs/study_search20.yaml --out runs/study_search20
# Results: docs/best_known.md.
name: study_search20
base:
  optimizer: {max_evaluations: 10000, swarm_size: 42}
  output: {figures: false}
  threads: 1
methods: [pso, cmaes, cmaes_hybrid]
objects: [parallelepiped, duck]
hands: [dlr_hit2]
seeds: [100, 101, 102, 103, 104, 105, 106, 107, 108, 109,
        110, 111, 112, 113, 114, 115, 116, 117, 118, 119]
workers: 2
executor: {kind: local}
