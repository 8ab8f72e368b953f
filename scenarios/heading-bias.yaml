# A biased sine turns the vehicle steadily (fig 4.25-4.26): the bias makes the fin's
# oscillation asymmetric, which adds a nearly constant yaw moment to the thrust. Here the
# amplitude is 3 V and a 0.5 V bias is switched on at t = 10 s, as in the bias experiments
# of ch 6.1.3 (fig 6.6).
name: biased heading run, A = 3 V, B = 0.5 V from t = 10 s (fig 4.25, 6.6)
preset: tethered
input:
  kind: schedule
  segments:
    - { t_s: 0.0, amplitude_v: 3.0, bias_v: 0.0, frequency_hz: 2.0 }
    - { t_s: 10.0, amplitude_v: 3.0, bias_v: 0.5, frequency_hz: 2.0 }
duration_s: 60
