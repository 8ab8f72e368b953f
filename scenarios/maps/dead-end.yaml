# A U-shaped (non-convex) obstacle opening toward the start, with the goal behind it.
# The greedy search swims into the pocket and is blocked (a dead end: it cannot swim
# backwards); the hybrid-A* fallback goes around the outside.
description: "Dead end: a U-shaped pocket facing the start, goal behind it"
workspace: { x_min_m: 0.0, x_max_m: 1.30, y_min_m: -0.10, y_max_m: 0.55 }
vehicle: { length_m: 0.110, width_m: 0.014, min_turn_radius_m: 0.050 }
start: { x_m: 0.15, y_m: 0.20, heading_deg: 0 }
goal: { x_m: 1.15, y_m: 0.20, heading_deg: 0 }
obstacles:
  - name: pocket
    vertices_m: [[0.50, 0.02], [0.80, 0.02], [0.80, 0.38], [0.50, 0.38], [0.50, 0.31],
                 [0.73, 0.31], [0.73, 0.09], [0.50, 0.09]]
