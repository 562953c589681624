# Starts in the best-known grasp's basin (issue 13): the default method (10,000 evaluations) from
# the reference grasp of session 10 with its contacts pulled halfway towards their centroid
# (configs/starts/, written by tools/contracted_start.py --pull 0.5), ten seeds, every final grasp
# validated in MuJoCo. The box:
#   pinograsp study configs/best_known_contracted.yaml --out runs/best_known_contracted
# the duck:
#   pinograsp study configs/best_known_contracted.yaml --out runs/best_known_contracted_duck \
#       --set 'objects=[duck]' --set base.seed_grasp.start=starts/duck_contracted.json
# then python tools/best_known.py on each (a better grasp raises the reference).
# Results: docs/best_known.md ("Starts in the reference's basin").
name: best_known_contracted
base:
  seed_grasp: {method: given, start: starts/parallelepiped_contracted.json}
  optimizer: {max_evaluations: 10000, swarm_size: 42, palm_coordinates: grasp_centre}
  output: {figures: false}
  threads: 1
methods: [cmaes]
objects: [parallelepiped]
hands: [dlr_hit2]
seeds: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]
workers: 2
executor: {kind: local}
