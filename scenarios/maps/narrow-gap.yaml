# A wall across the tank with one gap, off the straight line from start to goal.
# The gap is 0.050 m wide: 0.036 m of room for the vehicle line once both sides are grown
# by the half width 0.007 m. The greedy search (eq 7.5) heads straight at the wall; the
# planner reports how it ended and which planner got through the gap.
description: "Narrow gap: a wall with one 50 mm gap, 80 mm off the straight line"
workspace: { x_min_m: 0.0, x_max_m: 1.20, y_min_m: -0.25, y_max_m: 0.25 }
vehicle: { length_m: 0.110, width_m: 0.014, min_turn_radius_m: 0.050 }
start: { x_m: 0.15, y_m: 0.0, heading_deg: 0 }
goal: { x_m: 1.05, y_m: 0.0, heading_deg: 0 }
obstacles:
  - name: wall below the gap
    vertices_m: [[0.55, -0.26], [0.60, -0.26], [0.60, 0.055], [0.55, 0.055]]
  - name: wall above the gap
    vertices_m: [[0.55, 0.105], [0.60, 0.105], [0.60, 0.26], [0.55, 0.26]]
