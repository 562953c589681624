# Session 17: the session-16 default (configs/study_hand_free_patches.yaml) with the palm fits
# choosing finger assignments by a brief fit rather than the reach screen alone
# (seed_grasp.fit_prefits: the 24 best-screened assignments of each contact set fitted for 300
# cost evaluations, the 6 of least cost fitted again) and the fit's link cost keeping the
# fingertips off other fingers (seed_grasp.fit_tips). Over the same 20 seeds, paired:
#   pinograsp study configs/study_fit_prefits.yaml --out runs/study_fit_prefits
#   python tools/compare_studies.py runs/study_fit_prefits/runs.csv \
#       docs/study_hand_free_patches_runs.csv --method-a cmaes --method-b cmaes
# Results: docs/best_known.md ("Session 17").
name: study_fit_prefits
base:
  optimizer: {max_evaluations: 10000, swarm_size: 42, palm_coordinates: grasp_centre,
              cma_sigma: 0.005, fallback_after: 1500, palm_repair: 800, contact_patches: 60}
  seed_grasp: {method: contacts_first, assignments: 6, fit_evaluations: 1000, hand_free_patches: 60,
               fit_prefits: 24, fit_tips: true}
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
