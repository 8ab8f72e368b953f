# The bench strip with the relaxing electrics of Table 4.3: under a 4 V step it bends
# toward the anode quickly, then relaxes back toward the cathode (ch 2.3.1, eq 2.5).
name: bench strip with relaxation, 4 V step
preset: bench-strip-relaxing
input:
  kind: step
  voltage_v: 4.0
duration_s: 60
output:
  sample_rate_hz: 20
