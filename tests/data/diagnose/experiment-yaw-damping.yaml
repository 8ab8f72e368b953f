# The diagnosis experiment with a yaw damping the scenario of the diagnosis does not have:
# the "real" vehicle of an end-to-end test.
name: diagnosis experiment with yaw damping (30 s)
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
effects:
  - kind: yaw_damping
    linear_nms_per_rad: 0.0
    quadratic_nms2_per_rad2: 4.0e-5
