# The diagnosis experiment of the proof on withheld effects (docs/diagnose-validation.md):
# the Table 4.1-4.3 vehicle, a 4 V sine, a +0.6 V bias (a left turn) from 10 s, then 3 V
# with a -0.6 V bias from 20 s. A speed transient, two turns and an amplitude step excite
# surge, sway, yaw and the flapping.
name: diagnosis experiment (30 s)
preset: tethered
input:
  kind: schedule
  segments:
    - { t_s: 0.0, amplitude_v: 4.0, bias_v: 0.0, frequency_hz: 2.0 }
    - { t_s: 10.0, amplitude_v: 4.0, bias_v: 0.6, frequency_hz: 2.0 }
    - { t_s: 20.0, amplitude_v: 3.0, bias_v: -0.6, frequency_hz: 2.0 }
duration_s: 30
solver:
  rtol: 1.0e-5
  atol: 1.0e-9
