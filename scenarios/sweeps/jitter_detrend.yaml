# Study: how much head jitter does each detrender tolerate? (docs/studies.md)
# Vertical bounce of the sensor head 0..5 mm (std, frame to frame) x the four detrenders
# of processing.detrend (least squares, Huber, Tukey, Theil-Sen), over two seeds.
# Score: relative error of the run-averaged 100 mm roughness against the simulator's truth
# (roughness.relative_error.100mm) and the height RMSE of the profile.
base: ../quickstart.yaml
name: jitter_detrend
seeds: [1, 2]
set:
  frames: 20
  terrain.size_m: [1.0, 0.6]
  processing.running_average_frames: 10
axes:
  platform.jitter.vertical_std_m: [0, 0.0005, 0.001, 0.002, 0.005]
  processing.detrend: [ls, huber, tukey, theil-sen]
