# Session 14, not kept as the default: configs/study_hand_free_climbs.yaml with six hand-free
# contact sets instead of four (seed_grasp.contact_sets), seeds 100-109; run with validation
# off, then duck seed 103 (Q 0.2431, the duck's best feasible grasp known, holds 4/6) run again
# with it on (docs/best_known.md, "Session 14"):
#   pinograsp study configs/study_contact_sets6.yaml --out runs/study_contact_sets6 \
#       --set base.validation.enabled=false
#   python tools/compare_studies.py runs/study_contact_sets6/runs.csv \
#       runs/study_hand_free_climbs/runs.csv --method-a cmaes --method-b cmaes
name: study_contact_sets6
base:
  optimizer: {max_evaluations: 10000, swarm_size: 42, palm_coordinates: grasp_centre,
              cma_sigma: 0.005, fallback_after: 1500}
  seed_grasp: {method: contacts_first, contact_sets: 6}
  feasibility: {check_unreachable: true}
  output: {figures: false}
  threads: 1
methods: [cmaes]
objects: [parallelepiped, duck]
hands: [dlr_hit2]
seeds: [100, 101, 102, 103, 104, 105, 106, 107, 108, 109]
workers: 2
executor: {kind: local}
