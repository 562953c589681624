# The paper's second case study: DLR/HIT II on the 2056-triangle duck, the paper's disc
# map, the paper's objective read literally, and the paper's PSO (42 particles, c1 = c2 = 0.5,
# inertia 0.9 -> 0.4, 10,000 evaluations). See docs/paper_reproduction.md.
name: paper_duck
seed: 0
hand: {name: dlr_hit2}
object: {name: duck}
chart: {kind: disc}
contact: {mu: 0.4, num_edges: 8, torque_scale: null}
objective: {kind: paper}
optimizer: {method: pso, max_evaluations: 10000, swarm_size: 42, c1: 0.5, c2: 0.5, inertia_start: 0.9, inertia_end: 0.4}
# The feasibility rules of the paper reproduction (kept so that its numbers do not move): links
# may cut 1 mm into the object, force closure is epsilon > 0, no balancing squeeze is required.
# The defaults (configs/default.yaml) are stricter; see docs/validation.md.
feasibility: {link_clearance: null, force_closure_tolerance: 0.0, squeeze: false}
# The paper's seed grasp: random trial and error (the default approaches and closes the hand).
seed_grasp: {method: random}
