# The default (session 14): configs/study_fallback_chain.yaml with the hand-free search of
# session 14 (pinograsp.hand_free.best_contact_sets: 400 samples, the 16 best climbed 600
# evaluations each, the 4 best of those polished 1,000 each from a step of 0.01; the
# seed_grasp.hand_free_* defaults); over the same 20 seeds, paired with it:
#   pinograsp study configs/study_hand_free_climbs.yaml --out runs/study_hand_free_climbs
#   python tools/compare_studies.py runs/study_hand_free_climbs/runs.csv \
#       runs/study_fallback_chain/runs.csv --method-a cmaes --method-b cmaes
# Results: docs/best_known.md ("Session 14").
name: study_hand_free_climbs
base:
  optimizer: {max_evaluations: 10000, swarm_size: 42, palm_coordinates: grasp_centre,
              cma_sigma: 0.005, fallback_after: 1500}
  seed_grasp: {method: contacts_first}
  feasibility: {check_unreachable: true}
  output: {figures: false}
  threads: 1
methods: [cmaes]
objects: [parallelepiped, duck]
hands: [dlr_hit2]
seeds: [100, 101, 102, 103, 104, 105, 106, 107, 108, 109,
        110, 111, 112, 113, 114, 115, 116, 117, 118, 119]
workers: 2
executor: {kind: local}
