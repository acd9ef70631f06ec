# Study: the occlusion bias against the head's geometry (docs/roughness.md, "Occlusion bias:
# the head's geometry"). occlusion_bias.yaml moves only the laser plane under the default
# camera (0.27 m up), so the view angle and the range change together; here the camera's
# height moves too: the plane is viewed atan(height / ahead) below horizontal at a range
# sqrt(height^2 + ahead^2), and the stripe covers about 240 rows x range / 450 px across.
#   camera 0.27 m: plane at 0.17 / 0.25 / 0.33 m viewed 58 / 47 / 39 degrees down
#   camera 0.40 m: plane at 0.17 / 0.25 / 0.33 m viewed 67 / 58 / 50 degrees down
# The camera looks 55 degrees down in all six heads (a pinhole's rays do not depend on where
# it points, only which pixel sees the stripe; 55 keeps all six planes in view).
# Development seeds 11-13, 30 frames (0.3 m), quickstart processing (rows below confidence
# 0.6 dropped), follow_terrain off:
#   build/app/roughscan sweep scenarios/sweeps/occlusion_head.yaml --out out/occlusion_head -j 1
#   /usr/bin/python3 scripts/occlusion_study.py out/occlusion_head --figure docs/figures/occlusion_head.png \
#       --x missing --fit gravel,coarse_gravel
base: ../quickstart.yaml
name: occlusion_head
seeds: [11, 12, 13]
set:
  frames: 30
  terrain.size_m: [1.5, 0.6]
  platform.follow_terrain: false
  sensor.camera.look_down_deg: 55
axes:
  terrain.base.type: [fbm, dirt, mulch, gravel, coarse_gravel]
  sensor.camera.height_m: [0.27, 0.40]
  sensor.laser.ahead_m: [0.17, 0.25, 0.33]
