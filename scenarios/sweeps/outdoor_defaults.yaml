# Check of issue 24's "defaults that work outdoors" (docs/studies.md): no exposure key set,
# a 10 nm band-pass filter, sun 0 / 300 / 600 / 1000 W/m^2 x laser 30 and 200 mW (30 mW: at
# least the laser-power study's smallest power for 95 % of rows at 1000 W/m^2) x dirt,
# gravel and rough paper, on the 10 % check's set-up (quickstart.yaml, ground fixed under
# the head: docs/roughness.md), evaluation seeds 21-23 (the loop was tuned on 11-13).
# Scores: profile.detected_fraction >= 0.95 and |roughness.relative_error| <= 0.1 at every
# scale >= 20 mm:
#   /usr/bin/python3 scripts/sweep_plots.py DIR --metric profile.detected_fraction \
#     --threshold 0.95 --no-plots
base: ../quickstart.yaml
name: outdoor_defaults
seeds: [21, 22, 23]
set:
  frames: 60
  platform.follow_terrain: false
  sensor.camera.bandpass_nm: 10
  lighting.sun.elevation_deg: 60
axes:
  lighting.sun.irradiance_w_m2: [0, 300, 600, 1000]
  sensor.laser.power_mw: [30, 200]
  terrain.base.type: [dirt, gravel, rough_paper]
