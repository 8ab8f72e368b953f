# Closed loop with the ch 8 MIMO MRAC (eq 8.5-8.42) on the nonlinear vehicle at a camera's
# 20 Hz: track 5 mm/s with a 10 deg heading change at t = 15 s, as in fig 8.1 and 6.10.
# The seed's law runs at 1 kHz on a linear plant; sampled at 20 Hz it needs the normalized
# adaptive law, a slower reference model, a smaller heading gain and a light
# sigma-modification (docs/control.md, "MRAC on the nonlinear model").
name: ch 8 MRAC, 5 mm/s, heading 0 -> 10 deg at 15 s
preset: tethered
controller:
  kind: mrac
  plant: seed-eq-8.2          # structure (relative degree, observability index) and gain signs
  model_pole_rad_per_s: 1     # a of W_m = a lambda / ((s + a)(s + lambda))
  filter_pole_rad_per_s: 1    # lambda
  gamma_speed: 1              # Gamma_1 = I (eq 8.42)
  gamma_heading: 0.02         # Gamma_2 (the seed's 0.5 is for eq 6.5's weaker heading gain)
  normalization: 0.3          # m^2 = 1 + 0.3 xi^T xi
  sigma: 0.01                 # 1/s, against drift while the fin voltage saturates
reference:
  speed: [{ t_s: 0, speed_mps: 0.005 }]
  heading: [{ t_s: 0, heading_deg: 0 }, { t_s: 15, heading_deg: 10 }]
closed_loop:
  control_period_s: 0.05
duration_s: 40
