# The duck's best-known grasp of session 24 (issue 13; docs/best_known.md, "Session 24"): the
# default search (cmaes, 10,000 evaluations, seed 101) from the final grasp of the default search
# from the second-sharpest contact set of a hand-free draw (epsilon 0.2265, Q 0.2618), written by
#   python tools/contact_set_searches.py --seed 101 --set object.name=duck --sets 2 \
#       --draw hand_free --out runs/contact_sets_duck_101
# as its set1.json (configs/starts/duck_set_search_101.json); the final grasp is validated in
# MuJoCo. Then:
#   pinograsp study configs/best_known_set_start.yaml --out runs/best_known_set_start
#   python tools/best_known.py runs/best_known_set_start
name: best_known_set_start
base:
  seed_grasp: {method: given, start: starts/duck_set_search_101.json}
  optimizer: {max_evaluations: 10000, swarm_size: 42, palm_coordinates: grasp_centre,
              cma_sigma: 0.005, fallback_after: 1500, palm_repair: 800, contact_patches: 60}
  feasibility: {check_unreachable: true}
  output: {figures: false}
  threads: 1
methods: [cmaes]
objects: [duck]
hands: [dlr_hit2]
seeds: [101]
workers: 1
executor: {kind: local}
