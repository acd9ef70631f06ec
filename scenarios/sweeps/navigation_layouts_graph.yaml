# The benchmark of navigation_layouts.yaml with the OpenCV graph-segmentation baseline's
# regions driving the robot (navigation.segmentation.segmenter: graph; labelling roughness
# + colour): the same 20 runs (bend radius 1-5 m x layout seeds 201, 202 x shade / full
# sun),
# evaluation seeds never tuned on.
#   nice roughscan sweep scenarios/sweeps/navigation_layouts_graph.yaml --out out/nav_layouts_graph --jobs 2
base: ../navigation_layout.yaml
name: navigation_layouts_graph
seeds: [1]
set:
  sensor.laser.power_mw: 50
  sensor.camera.bandpass_nm: 10
  sensor.camera.bandpass_in_surveys: false
  # The filter's swing changes the light by about 40x; the exposure loop recovers x5.3 per
  # frame, so each survey view waits 3 frames (with 1 the first view clipped: development
  # seed 101, docs/navigation.md "The filter and the survey camera").
  navigation.survey.settle_frames: 3
  lighting.sun.elevation_deg: 60
  navigation.run_baseline: false
  navigation.segmentation.segmenter: graph
axes:
  terrain.regions.0.min_bend_radius_m: [1, 2, 3, 4, 5]
  terrain.regions.0.layout_seed: [201, 202]
  lighting.sun.irradiance_w_m2: [0, 1000]
