# Study: how much of the stripe do stones hide from the camera, and how much does that bias
# the roughness? (docs/roughness.md, "Occlusion bias")
# Every surface class x where the laser plane meets the ground (the default head's camera
# is fixed 0.27 m up looking 45 degrees down; a plane 0.17 m ahead is viewed 58 degrees down,
# 0.27 m 45 degrees, 0.40 m 34 degrees), on the development seeds 11-13.
# Scores: profile.hidden_fraction (rows whose lit point the camera cannot see) and the
# roughness error against the ground truth, roughness.relative_error.<S>mm (and against the
# truth at the measured positions, roughness.paired_relative_error.<S>mm):
#   build/app/roughscan sweep scenarios/sweeps/occlusion_bias.yaml --out out/occlusion_bias
#   /usr/bin/python3 scripts/occlusion_study.py out/occlusion_bias --figure docs/figures/occlusion_bias.png
# Quickstart processing (red-green, Gaussian centres, rows below confidence 0.6 dropped),
# follow_terrain off (the head level, as the 10 % check), 40 frames (0.4 m).
base: ../quickstart.yaml
name: occlusion_bias
seeds: [11, 12, 13]
set:
  frames: 40
  terrain.size_m: [1.5, 0.6]
  platform.follow_terrain: false
axes:
  terrain.base.type: [fbm, dirt, mulch, rough_paper, gravel, coarse_gravel, grass]
  sensor.laser.ahead_m: [0.17, 0.22, 0.27, 0.40]
