# Study: how strong must the laser be in direct sun? (docs/studies.md)
# Laser power 0.5..50 mW (9 log steps) x direct sun 0 and 1000 W/m^2, without and with a
# 10 nm band-pass filter centred on the laser line, with one and with three stripes.
# Scores: the fraction of visible rows where the stripe was found within 2 px
# (profile.detected_fraction) and the roughness error at 100 mm. Question answered: the
# smallest power keeping detection >= 95 % at 1000 W/m^2, with and without the filter:
#   /usr/bin/python3 scripts/sweep_plots.py DIR --metric profile.detected_fraction \
#     --threshold 0.95 --no-plots
# Small runs (1.0 x 0.6 m terrain, 8 frames) so the 72 runs take minutes; refine the grid
# (steps, more sun levels) on a cluster (docs/cluster.md).
base: ../quickstart.yaml
name: laser_power
seeds: [1]
set:
  frames: 8
  terrain.size_m: [1.0, 0.6]
  lighting.sun.elevation_deg: 60
  processing.running_average_frames: 10
axes:
  sensor.laser.power_mw: {from: 0.5, to: 50, steps: 9, scale: log}
  lighting.sun.irradiance_w_m2: [0, 1000]
  sensor.camera.bandpass_nm: [0, 10]
  sensor.laser.stripes: [1, 3]
