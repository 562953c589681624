# Session 23: the default with four distinct grasps a run (output.grasps 4): the search keeps
# what it finds, and each grasp it does not keep is searched from the next of the seed stage's
# other candidates with output.grasp_search (1,500) evaluations of its own
# (pinograsp/further_grasps.py). The final grasps are the default's, bit for bit; what this
# measures is how often one of a run's kept grasps holds when its final grasp does not:
#   pinograsp study configs/study_grasps4.yaml --out runs/study_grasps4
# Results: docs/best_known.md ("Session 23"), docs/study_grasps4_duck_runs.csv and
# docs/study_grasps4_box_runs.csv: the finals the default's bit for bit (18/20 hold on each
# object), a kept grasp that holds in 20/20 runs on each.
name: study_grasps4
base:
  optimizer: {max_evaluations: 10000, swarm_size: 42, palm_coordinates: grasp_centre,
              cma_sigma: 0.005, fallback_after: 1500, palm_repair: 800, contact_patches: 60}
  seed_grasp: {method: contacts_first, assignments: 6, fit_evaluations: 1000, hand_free_patches: 60,
               fit_prefits: 24, fit_tips: true,
               hand_free_sigma: 0.03, hand_free_evaluations: 3000, fit_mirrors: true,
               hand_free_samples: 1600, hand_free_climbs: 64, hand_free_polished: 16}
  feasibility: {check_unreachable: true}
  output: {figures: false, grasps: 4}
  threads: 1
methods: [cmaes]
objects: [duck, parallelepiped]
hands: [dlr_hit2]
seeds: [100, 101, 102, 103, 104, 105, 106, 107, 108, 109,
        110, 111, 112, 113, 114, 115, 116, 117, 118, 119]
workers: 2
executor: {kind: local}
