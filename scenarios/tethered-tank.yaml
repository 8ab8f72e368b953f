# The tethered vehicle of Tables 4.1-4.3 with the disturbances of a real tank (issue 13,
# item 5): the power cable's drag (ch 4.3.1, 4.7) and the water's resistance to
# the head's rotation (ch 4.6), at the catalog's typical magnitudes (docs/diagnose.md).
# For `ipmc plan MAP --track scenarios/tethered-tank.yaml --track-camera camera:fps=3`.
name: tethered vehicle in a tank (tether drag, yaw damping)
preset: tethered
input:
  kind: sine
  amplitude_v: 4.0
  bias_v: 0.0
  frequency_hz: 2.0
duration_s: 60
effects:
  - kind: tether_drag
    linear_n_per_mps: 5.0e-4
  - kind: yaw_damping
