# A disturbance faster than the estimators follow: does any estimate of f
# help when f changes faster than the observer's bandwidth (L = 20 1/s,
# 3.2 Hz) and BEL's effective one (47 1/s, 7.5 Hz)? An estimate that lags a
# sinusoid by more than a quarter period adds to the error instead of
# cancelling it. The `arms` scenario (ideal plant, every control arm) with:
#
# - disturbance: 2 N and 0.5 N m at 10 Hz (63 rad/s, three times the
#   observer's bandwidth and above BEL's) from t = 0, its phase drawn per
#   seed by the sweep `fast_disturbance`; the amplitude is learning's step.
# - duration 10 s: the disturbance is stationary, so there is no change time
#   and the steady part (from the settling time on) is what is compared.
name: fast_disturbance
description: >-
  The control arms on the ideal plant under a sinusoidal disturbance faster
  than both the disturbance observer and BEL follow, with the model error of
  the learning scenario.
base: arms
disturbance: !SinusoidDisturbance
  magnitude: [2.0, 0.5]
  frequency: 10.0
duration: 10.0
