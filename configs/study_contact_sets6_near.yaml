# Session 17: configs/study_near_feasible.yaml with six hand-free contact sets instead of four
# (seed_grasp.contact_sets: 6): in 6 of 20 box seeds none of the four sets puts the contacts on the
# +-x faces (the best-known grasp's family), and the start chosen by its set's epsilon takes a
# near-feasible candidate of the strongest set. Over the same 20 seeds, paired:
#   pinograsp study configs/study_contact_sets6_near.yaml --out runs/study_contact_sets6_near
#   python tools/compare_studies.py runs/study_contact_sets6_near/runs.csv \
#       docs/study_fit_prefits_runs.csv --method-a cmaes --method-b cmaes
# Results: docs/best_known.md ("Session 17").
name: study_contact_sets6_near
base:
  optimizer: {max_evaluations: 10000, swarm_size: 42, palm_coordinates: grasp_centre,
              cma_sigma: 0.005, fallback_after: 1500, palm_repair: 800, contact_patches: 60}
  seed_grasp: {method: contacts_first, contact_sets: 6, assignments: 6, fit_evaluations: 1000, hand_free_patches: 60,
               fit_prefits: 24, fit_tips: true, near_feasible: 0.0005}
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
