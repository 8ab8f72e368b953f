# The tethered vehicle of ch 4.3-4.4 (Tables 4.1-4.3, two elements) driven by a 4 V, 2 Hz
# sine, as in fig 4.20. This is also the embedded default of `ipmc simulate`.
name: tethered vehicle, 4 V sine at 2 Hz (fig 4.20)
preset: tethered
input:
  kind: sine
  amplitude_v: 4.0
  bias_v: 0.0
  frequency_hz: 2.0
duration_s: 60
output:
  sample_rate_hz: 50
