# The 4.5 cm gold-electrode strip of ch 3 (Table 3.1, Tables 3.2/3.4) clamped at the
# origin along +x in air, four elements, a 4 V step applied uniformly (fig 3.9, 3.11, 3.12).
name: bench strip, 4 V step (fig 3.9-3.12)
preset: bench-strip
input:
  kind: step
  voltage_v: 4.0
duration_s: 30
output:
  sample_rate_hz: 20
