# pinograsp's defaults: the DLR/HIT II hand, the low-distortion chart (direction where the object
# is star-shaped about its COM, else projection), the isotropy-rewarding objective, and CMA-ES
# (cma, IPOP restarts) from the contacts-first seed grasp: better than the paper's PSO at the same 10,000
# evaluations on both paper objects (p = 1.9e-6, docs/best_known.md "Session 15"),
# moving the palm relative to the grasp centre (palm_coordinates; better on the duck, p = 0.006).
# Point it at your own mesh:  pinograsp run configs/default.yaml --set object.path=my.stl --set object.scale=0.001
name: default
seed: 0
hand: {name: dlr_hit2}
object: {name: parallelepiped}
chart: {kind: auto}
contact: {mu: 0.4, num_edges: 8, torque_scale: null}
objective: {kind: weighted, rho_weight: 1.0, isotropy_weight: 0.1}
# the search starts from the best hand-free contacts with a palm fitted to reach them
# (pinograsp/contacts_first.py; an infeasible start is repaired by the search, two other
# candidates and then the approach seed its fallbacks, fallback_after evaluations each), with a
# step small enough to move corner contacts without losing them (cma_sigma 0.005): over 20
# validated seeds, box median 0.2182 (session 12) -> 0.2709 (session 13) -> 0.2967 -> 0.2962
# (session 15, worst run 0.1970 -> 0.2212), duck 0.1932 -> 0.2125 -> 0.2175 -> 0.2180 (worst
# 0.1693 -> 0.2014) with the palm repair below; six finger assignments a contact set with fits
# twice as long make most starts feasible (box 8 -> 14 of 20, duck 5 -> 19): duck median 0.2211
# (worst 0.2139; p = 0.03 against session 14), box 0.2953 (docs/best_known.md "Session 15"); the
# seed search takes about 25 s (one core); the contact sets' last hand-free climbs keep each
# contact on its face (hand_free_patches, below); the 6 assignments fitted are the least-cost of
# the 24 best-screened after a brief fit each, the fit keeping fingertips off other fingers
# (fit_prefits, fit_tips; pinograsp/contacts_first.py): box median 0.3042 -> 0.3127 over 20 seeds,
# 15 better (p = 0.007), duck unchanged (p = 0.70); the seed search about 15 s longer
# (docs/best_known.md "Session 17"); the contact sets' last hand-free climbs three times wider and
# longer (hand_free_sigma 0.03, hand_free_evaluations 3000): the duck's hand-free maxima lie
# beyond the narrow climbs' reach; over 40 validated seeds duck median 0.2190 -> 0.2246, 26 of 40
# better (p = 0.04), box not changed that 40 seeds can show (0.3135 -> 0.3120, p = 0.47);
# docs/best_known.md "Session 18"; each contact set's mirror image through a principal plane of the
# object competes with it for the palm fits (fit_mirrors, pinograsp/mirrors.py: a right hand
# reaches a set and its image differently; the box has images of every set's epsilon, the duck
# none, its runs unchanged): over 40 validated box seeds median 0.3120 -> 0.3166, 26 of 40 better
# (p = 0.007), worst run 0.2743 -> 0.2913, within 10 % of the best known 30 -> 37, all 40 holding
# (docs/best_known.md "Session 19"); four times the hand-free search, more of it polished (1,600
# samples, 64 brief climbs, the 16 best polished and the 4 best of those fitted:
# hand_free_polished; a brief climb's epsilon ranks poorly what its polish reaches): over 40
# validated seeds box median 0.3166 -> 0.3322, 35 of 40 better (p 1.5e-6), within 5 % of the best
# known 16 -> 33 of 40 (seeds 100-119: 9 -> 17), 36 of 40 holding (40 before); duck 0.2246 ->
# 0.2265, 27 of 40 better (p 0.04); a run takes about twice as long (docs/best_known.md
# "Session 20")
# the start is the best-scored candidate of the sharpest contact set among the candidates that
# are feasible, pass every geometric check (failing only the squeeze or force closure) or miss by
# at most 20 micrometres (near_feasible 2e-5 with near_valid; pinograsp/seed.py): the starts
# that reach 5 % of the best known on every random stream are such candidates of the sharpest
# set (tools/contact_set_searches.py --streams 5); over 20 validated seeds (100-119) within 5 %
# of the best known: box 17 -> 19, duck 0 -> 2, medians unchanged (p 0.29, 0.87), holding
# 36 of 40 either way (box 18 -> 19, duck 18 -> 17; docs/best_known.md "Session 25")
seed_grasp: {method: contacts_first, assignments: 6, fit_evaluations: 1000, hand_free_patches: 60,
             fit_prefits: 24, fit_tips: true, hand_free_sigma: 0.03, hand_free_evaluations: 3000,
             fit_mirrors: true, hand_free_samples: 1600, hand_free_climbs: 64,
             hand_free_polished: 16, near_feasible: 2.0e-5, near_valid: true}
# an infeasible start's palm pose is searched alone first, its contacts kept (palm_repair, at
# most 800 evaluations; pinograsp/methods/palm_repair.py; docs/best_known.md "Session 15");
# each contact stays on the smooth patch it starts on, a step across an edge sharper than 60
# degrees putting it on the edge (contact_patches; pinograsp/surface_patches.py): over 40 box
# seeds 27 better than without (p = 0.006), median 0.2971 -> 0.2998; with hand_free_patches
# 0.3054, 40 of 40 holding (docs/best_known.md "Session 16"); the duck is one smooth patch
optimizer: {method: cmaes, max_evaluations: 10000, swarm_size: 42, cma_sigma: 0.005,
            palm_coordinates: grasp_centre, fallback_after: 1500, palm_repair: 800,
            contact_patches: 60}
# an unreachable candidate is scored by every check at the IK's closest configuration, not by its
# reach shortfall alone (docs/evaluation.md; box median 0.1897 -> 0.2182 over 20 seeds, p = 0.03)
feasibility: {check_unreachable: true}
