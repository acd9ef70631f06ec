# Benchmark: does the navigation loop follow paths it was not tuned on? (docs/navigation.md,
# "Benchmark"). 20 seeded layouts of scenarios/navigation_layout.yaml (centre-line follower
# on), paired (`together: layout`, docs/sweeps.md): layout seeds 301-320, the smallest bend
# radius 1, 2, 3, 4, 5 m four times over (terrain.regions.0.min_bend_radius_m), 301-305 and
# 311-315 in shade, 306-310 and 316-320 in full sun (1000 W/m², elevation 60 degrees), so
# every radius is run twice in each light. Every path is 0.8-1.2 m wide (its width varies
# along it), with seeded patches and rocks. Three labellings (navigation.labelling, the
# fastest axis: `--shard 0/3` is the 20 roughness + colour runs, 1/3 colour only, 2/3
# roughness only; `roughscan sweep merge` joins them); the OpenCV graph-segmentation baseline
# driving is navigation_layouts_graph.yaml.
# The layout seeds here (run seed 1 for the noise) are evaluation seeds: nothing was tuned
# on them (development used run seeds 101-110, and layout seeds 201, 202 were an earlier
# benchmark's). Every run uses the head that sees the stripe in both lights: one
# 50 mW stripe behind a 10 nm band-pass filter that swings out while the laser is off
# (sensor.camera.bandpass_in_surveys: false), so the survey views keep their colour
# (docs/navigation.md, "The filter and the survey camera").
# Scores per run: navigation.distance_followed_m (success: >= 10 m without leaving the path),
# navigation.cross_track_error_mean_m, survey.traversable_pixel_accuracy.
#   nice roughscan sweep scenarios/sweeps/navigation_layouts.yaml --out out/nav_rc --jobs 2 --shard 0/3
#   /usr/bin/python3 scripts/navigation_table.py out/nav_rc out/nav_layouts_graph:graph
base: ../navigation_layout.yaml
name: navigation_layouts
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
axes:
  terrain.regions.0.layout_seed: {together: layout, values: [301, 302, 303, 304, 305, 306, 307, 308, 309, 310, 311, 312, 313, 314, 315, 316, 317, 318, 319, 320]}
  terrain.regions.0.min_bend_radius_m: {together: layout, values: [1, 2, 3, 4, 5, 1, 2, 3, 4, 5, 1, 2, 3, 4, 5, 1, 2, 3, 4, 5]}
  lighting.sun.irradiance_w_m2: {together: layout, values: [0, 0, 0, 0, 0, 1000, 1000, 1000, 1000, 1000, 0, 0, 0, 0, 0, 1000, 1000, 1000, 1000, 1000]}
  navigation.labelling: [roughness_colour, colour, roughness]
