# The default method (cmaes, grasp-centred palm) started from the census start
# (seed_grasp.method: census, pinograsp/census.py: the best hand-free grasp of 2,000 random palm
# poses, the approach seed its fallback) with infeasible candidates graded by every check and by
# their force-closure deficit (feasibility.check_unreachable, grade_force_closure), over the 20
# seeds of configs/study_palm_coordinates.yaml; paired with that study:
#   pinograsp study configs/study_census.yaml --out runs/study_census
#   python tools/compare_studies.py runs/study_census/runs.csv \
#       runs/study_palm_coordinates/runs.csv --method-a cmaes --method-b cmaes
# Results: docs/best_known.md (the census start).
name: study_census
base:
  optimizer: {max_evaluations: 10000, swarm_size: 42, palm_coordinates: grasp_centre}
  seed_grasp: {method: census}
  feasibility: {check_unreachable: true, grade_force_closure: true}
  output: {figures: false}
  threads: 1
methods: [cmaes]
objects: [parallelepiped, duck]
hands: [dlr_hit2]
seeds: [100, 101, 102, 103, 104, 105, 106, 107, 108, 109,
        110, 111, 112, 113, 114, 115, 116, 117, 118, 119]
workers: 2
executor: {kind: local}
