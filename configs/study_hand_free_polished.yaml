# Session 20: the default with a wider hand-free search whose brief climbs are polished in
# greater number (seed_grasp.hand_free_samples 1600, hand_free_climbs 64, hand_free_polished 16:
# the 16 best of 64 brief climbs polished, the 4 best of those fitted): a brief climb's epsilon
# ranks poorly what its polish reaches. Paired with the default on the same seeds:
#   pinograsp study configs/study_hand_free_polished.yaml --out runs/study_hand_free_polished
#   python tools/compare_studies.py runs/study_hand_free_polished/runs.csv \
#       docs/study_hand_free_wide_runs.csv --method-a cmaes --method-b cmaes   (the duck;
#   the box: docs/study_mirrors_runs.csv); the box's seeds 120-139 with
#   --set objects=[parallelepiped] --set 'seeds=[120, 121, ..., 139]'
# Results: docs/best_known.md ("Session 20").
name: study_hand_free_polished
base:
  optimizer: {max_evaluations: 10000, swarm_size: 42, palm_coordinates: grasp_centre,
              cma_sigma: 0.005, fallback_after: 1500, palm_repair: 800, contact_patches: 60}
  seed_grasp: {method: contacts_first, assignments: 6, fit_evaluations: 1000, hand_free_patches: 60,
               fit_prefits: 24, fit_tips: true,
               hand_free_sigma: 0.03, hand_free_evaluations: 3000, fit_mirrors: true,
               hand_free_samples: 1600, hand_free_climbs: 64, hand_free_polished: 16}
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
