# Closed loop with the ch 6 decoupling controller D = G^-1 Q (I - Q)^-1 designed from the
# seed's printed plant (eq 6.1, 6.3, 6.5; Q with omega_n^2 = 2, zeta = 1; A within +/-4 V,
# B within +/-0.5 V): the coupling the seed itself observes with the linear-model decoupler
# on the nonlinear vehicle (fig 6.11). On ipmc's vehicle it does not track: the amplitude
# cycles between 0 and 4 V and the heading runs away from about 20 s (docs/control.md,
# "Sensitivity to the model").
name: ch 6 decoupling control from the printed plant, 5 mm/s, 10 deg at 15 s
preset: tethered
controller:
  kind: decoupling
  plant: seed-eq-8.2
reference:
  speed: [{ t_s: 0, speed_mps: 0.005 }]
  heading: [{ t_s: 0, heading_deg: 0 }, { t_s: 15, heading_deg: 10 }]
duration_s: 40
