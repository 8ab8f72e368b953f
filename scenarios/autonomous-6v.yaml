# The autonomous vehicle of ch 4.5-4.6 (Table 4.4 head, Table 4.2 fin, Table 4.3 electrics)
# on its two 3 V batteries: a 6 V, 2 Hz sine (fig 4.24). The on-board supply allows 6 V, so
# the saturation limit is raised to 6 V.
# With the seed's resistive model this heavy head swims TAIL FIRST (x = -0.483 m after 60 s):
# its yaw recoil is too small for the fin to make thrust (docs/model.md, "Thrust of a
# resistive fin"). Add `effects: [{kind: reactive_thrust}]` for the trailing edge's reactive
# thrust, which the seed's model lacks.
name: autonomous vehicle, 6 V sine at 2 Hz (fig 4.24)
preset: autonomous
input:
  kind: sine
  amplitude_v: 6.0
  frequency_hz: 2.0
  limit_v: 6.0
duration_s: 60
