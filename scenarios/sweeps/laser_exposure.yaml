# Study: why the filtered single stripe levels off near 91 % in full sun (docs/studies.md).
# Behind the 10 nm band-pass filter the camera sees only red, so the auto-exposure sets the
# dim in-band background to its target (sensor.camera.exposure_control.target, 0.45 of
# full scale by default) and a strong stripe clips at 255. This sweep repeats the filtered, one-stripe,
# 1000 W/m^2 column of laser_power.yaml for three exposure targets:
#   /usr/bin/python3 scripts/sweep_plots.py DIR --metric profile.detected_fraction \
#     --threshold 0.95 --no-plots
base: ../quickstart.yaml
name: laser_exposure
seeds: [1]
set:
  frames: 8
  terrain.size_m: [1.0, 0.6]
  lighting.sun.elevation_deg: 60
  lighting.sun.irradiance_w_m2: 1000
  sensor.camera.bandpass_nm: 10
  sensor.laser.stripes: 1
  processing.running_average_frames: 10
axes:
  sensor.laser.power_mw: {from: 0.5, to: 50, steps: 9, scale: log}
  sensor.camera.exposure_control.target: [0.45, 0.2, 0.1]
