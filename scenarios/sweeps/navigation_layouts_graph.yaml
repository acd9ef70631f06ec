# The benchmark of navigation_layouts.yaml with the OpenCV graph-segmentation baseline's
# regions driving the robot (navigation.segmentation.segmenter: graph; labelling roughness
# + colour): the same 20 layouts (layout seeds 301-320, bend radius 1-5 m, shade / full sun,
# paired as there), evaluation seeds never tuned on.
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
  terrain.regions.0.layout_seed: {together: layout, values: [301, 302, 303, 304, 305, 306, 307, 308, 309, 310, 311, 312, 313, 314, 315, 316, 317, 318, 319, 320]}
  terrain.regions.0.min_bend_radius_m: {together: layout, values: [1, 2, 3, 4, 5, 1, 2, 3, 4, 5, 1, 2, 3, 4, 5, 1, 2, 3, 4, 5]}
  lighting.sun.irradiance_w_m2: {together: layout, values: [0, 0, 0, 0, 0, 1000, 1000, 1000, 1000, 1000, 0, 0, 0, 0, 0, 1000, 1000, 1000, 1000, 1000]}
