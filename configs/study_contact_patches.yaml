# Session 16: the default (configs/default.yaml as of session 15) with each contact kept on the
# smooth patch its search starts on (optimizer.contact_patches: 60 degrees; a step the chart maps
# across a sharper edge puts the contact on the edge: pinograsp/surface_patches.py). On the box
# the best grasps' contacts sit on its edges, where half of a search's steps fell off the face.
# Over the same 20 seeds, paired with the session-15 default:
#   pinograsp study configs/study_contact_patches.yaml --out runs/study_contact_patches
#   python tools/compare_studies.py runs/study_contact_patches/runs.csv \
#       docs/study_assignments6_runs.csv --method-a cmaes --method-b cmaes
# Results: docs/best_known.md ("Session 16").
name: study_contact_patches
base:
  optimizer: {max_evaluations: 10000, swarm_size: 42, palm_coordinates: grasp_centre,
              cma_sigma: 0.005, fallback_after: 1500, palm_repair: 800, contact_patches: 60}
  seed_grasp: {method: contacts_first, assignments: 6, fit_evaluations: 1000}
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
