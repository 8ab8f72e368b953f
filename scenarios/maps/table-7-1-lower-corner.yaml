# The Table 7.1 map (table-7-1.yaml) with the third obstacle's top corner 20 mm lower,
# at (1.235, 0.291) m instead of (1.235, 0.311) m. The seed prints no obstacle coordinates,
# so both are ipmc's choice; table-7-1.yaml stays the reference map. With the default 5 mm
# clearance margin the seed's greedy search (eq 7.1-7.6) is blocked by the old corner at
# step 216 and the hybrid A* fallback plans table-7-1.yaml (250-360 ms on 2 loaded cores);
# here the greedy search gets through (40-90 ms), which shows how sensitive the greedy
# search is to one vertex. docs/planning.md has the numbers of both.
# The seed's illustrative example (ch 7.2, Table 7.1, fig 7.3-7.5).
#
# Start, goal, vehicle size, weights and steps are Table 7.1's. The seed prints no
# obstacle coordinates: the four obstacles below are OUR choice, laid out as the text
# describes fig 7.3-7.5 -- the first forces the path to level off below it, the vehicle
# passes close to the second, needs a sharp turn for the third (a non-convex chevron)
# and passes the fourth before turning into the -30 degree goal heading.
description: "Table 7.1 example with the third obstacle's top corner 20 mm lower (greedy search gets through with the 5 mm margin)"
workspace: { x_min_m: -0.02, x_max_m: 1.55, y_min_m: -0.10, y_max_m: 0.42 }
vehicle:
  length_m: 0.110          # R, Table 7.1
  width_m: 0.014           # w, Table 7.1
  min_turn_radius_m: 0.050 # not in the seed; see docs/planning.md
start: { x_m: 0.110, y_m: 0.040, heading_deg: 0 }
goal: { x_m: 1.40, y_m: 0.260, heading_deg: -30 }
obstacles:
  - name: first
    vertices_m: [[0.30, 0.085], [0.47, 0.080], [0.50, 0.24], [0.33, 0.27]]
  - name: second
    vertices_m: [[0.56, -0.08], [0.74, -0.08], [0.66, 0.060]]
  - name: third
    vertices_m: [[0.80, -0.08], [1.02, -0.08], [1.06, 0.04], [1.10, -0.08], [1.30, -0.08], [1.30, 0.10], [1.235, 0.291], [0.78, 0.10]]
  - name: fourth
    vertices_m: [[0.98, 0.33], [1.12, 0.32], [1.10, 0.40], [1.00, 0.41]]
planner:
  w1: 100                  # Table 7.1
  w2: 10                   # Table 7.1
  w3: 1                    # Table 7.1
  near_goal_distance_m: 0.075  # Delta L, Table 7.1
  step_m: 0.005            # Delta R, Table 7.1
timing:
  time_span_s: 300         # ch 7.2
