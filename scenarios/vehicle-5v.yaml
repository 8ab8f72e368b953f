# The tethered vehicle of ch 4.3-4.4 driven by a 5 V, 2 Hz sine (fig 4.20).
name: tethered vehicle, 5 V sine at 2 Hz (fig 4.20)
preset: tethered
input:
  kind: sine
  amplitude_v: 5.0
  frequency_hz: 2.0
duration_s: 60
