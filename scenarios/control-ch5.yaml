# Closed loop with the ch 5 proportional laws (eq 5.2-5.5, K_v = 1100, K_phi = 50): track
# 5 mm/s with a 10 deg heading change at t = 15 s, as in fig 6.10-6.11 and 5.8.
name: ch 5 speed and heading control, 5 mm/s, heading 0 -> 10 deg at 15 s
preset: tethered
controller:
  kind: proportional
reference:
  speed: [{ t_s: 0, speed_mps: 0.005 }]
  heading: [{ t_s: 0, heading_deg: 0 }, { t_s: 15, heading_deg: 10 }]
closed_loop:
  control_period_s: 0.05
duration_s: 40
