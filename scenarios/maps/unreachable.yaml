# The goal sits in a closed pen of four walls: no path exists. The planner must say so
# within a bounded time (exit status 1), not search forever.
description: "Unreachable goal: enclosed by four walls"
workspace: { x_min_m: 0.0, x_max_m: 1.20, y_min_m: -0.30, y_max_m: 0.30 }
vehicle: { length_m: 0.110, width_m: 0.014, min_turn_radius_m: 0.050 }
start: { x_m: 0.15, y_m: 0.0, heading_deg: 0 }
goal: { x_m: 0.90, y_m: 0.0, heading_deg: 0 }
obstacles:
  - name: pen west
    vertices_m: [[0.70, -0.20], [0.72, -0.20], [0.72, 0.20], [0.70, 0.20]]
  - name: pen east
    vertices_m: [[1.08, -0.20], [1.10, -0.20], [1.10, 0.20], [1.08, 0.20]]
  - name: pen south
    vertices_m: [[0.70, -0.22], [1.10, -0.22], [1.10, -0.20], [0.70, -0.20]]
  - name: pen north
    vertices_m: [[0.70, 0.20], [1.10, 0.20], [1.10, 0.22], [0.70, 0.22]]
