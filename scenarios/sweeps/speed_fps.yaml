# Study: how fast may the robot go at a given frame rate? (docs/studies.md)
# Forward speed 0.05..1 m/s x frame rate 5..30 fps: where motion estimation (the ground
# shift between frames grows as speed / fps) and frame differencing break down.
# Scores: detection, roughness error at 100 mm, height RMSE. 12 frames per run; the
# terrain is 3 m long so the fastest, slowest-frame-rate run (1 m/s at 5 fps) stays on it.
base: ../quickstart.yaml
name: speed_fps
seeds: [1]
set:
  frames: 12
  terrain.size_m: [3.0, 0.6]
  processing.max_speed_m_s: 1.0
  processing.running_average_frames: 10
axes:
  platform.speed_m_s: [0.05, 0.1, 0.2, 0.4, 0.7, 1.0]
  sensor.camera.fps: [5, 10, 20, 30]
