name: bench strip, chirp 0.05-5 Hz over 40 s (the electrical identification of ch 3.3, shortened)
preset: bench-strip
input:
  kind: chirp
  amplitude_v: 2.0
  f0_hz: 0.05
  f1_hz: 5.0
  sweep_s: 40
duration_s: 40
output:
  sample_rate_hz: 100
