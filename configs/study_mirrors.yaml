# Session 19: the default (configs/default.yaml, the same settings as
# configs/study_hand_free_wide.yaml) with each hand-free contact set's mirror image competing
# with it for the palm fits (seed_grasp.fit_mirrors: true, pinograsp/mirrors.py). The box is
# symmetric about its three principal planes, so every set has an image of the same epsilon,
# which a right hand reaches differently; the duck has none within 1 % (its runs are the
# default's). Over the same 40 seeds, paired:
#   pinograsp study configs/study_mirrors.yaml --out runs/study_mirrors
#   pinograsp study configs/study_mirrors.yaml --out runs/study_mirrors_120 \
#       --set 'seeds=[120, 121, 122, 123, 124, 125, 126, 127, 128, 129, 130, 131, 132, 133, 134, 135, 136, 137, 138, 139]'
#   python tools/compare_studies.py runs/study_mirrors/runs.csv \
#       docs/study_hand_free_wide_runs.csv --method-a cmaes --method-b cmaes
# Results: docs/best_known.md ("Session 19").
name: study_mirrors
base:
  optimizer: {max_evaluations: 10000, swarm_size: 42, palm_coordinates: grasp_centre,
              cma_sigma: 0.005, fallback_after: 1500, palm_repair: 800, contact_patches: 60}
  seed_grasp: {method: contacts_first, assignments: 6, fit_evaluations: 1000, hand_free_patches: 60,
               fit_prefits: 24, fit_tips: true,
               hand_free_sigma: 0.03, hand_free_evaluations: 3000, fit_mirrors: true}
  feasibility: {check_unreachable: true}
  output: {figures: false}
  threads: 1
methods: [cmaes]
objects: [parallelepiped]
hands: [dlr_hit2]
seeds: [100, 101, 102, 103, 104, 105, 106, 107, 108, 109,
        110, 111, 112, 113, 114, 115, 116, 117, 118, 119]
workers: 2
executor: {kind: local}
