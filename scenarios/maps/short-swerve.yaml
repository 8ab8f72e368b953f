# A short tracking exercise (about 100 s of swimming at 3-4 mm/s): one block reaches 5 mm
# over the straight line from start to goal, so the path swerves over it and back
# down to the goal. The span was 50 s: with the envelope's speed schedule slowing to
# 1.9-3 mm/s in the swerve, 50 s forced an 8.7 mm/s cruise and a hard deceleration into
# the climb, where the head turned 60 deg while the course lagged it by up to 45 deg
# and the tail touched the block (docs/planning.md). Small enough that `ipmc plan --track` runs in seconds; the end-to-end
# tests of the tracking use it. Vehicle size as Table 7.1, with a 5 mm safety margin so
# that a tracking error of a few millimetres does not make the body touch the block.
description: "Short swerve: one block across the straight line, about 0.32 m of path"
workspace: { x_min_m: 0.0, x_max_m: 0.50, y_min_m: -0.12, y_max_m: 0.14 }
vehicle: { length_m: 0.110, width_m: 0.014, min_turn_radius_m: 0.050, safety_margin_m: 0.005 }
start: { x_m: 0.13, y_m: 0.0, heading_deg: 0 }
goal: { x_m: 0.44, y_m: 0.0, heading_deg: 0 }
obstacles:
  - name: block
    vertices_m: [[0.24, -0.13], [0.29, -0.13], [0.29, 0.005], [0.24, 0.005]]
timing:
  time_span_s: 100
