# Benchmark: does the navigation loop follow paths it was not tuned on? (docs/navigation.md,
# "Benchmark"). 20 seeded layouts of scenarios/navigation_layout.yaml: the smallest bend
# radius 1 to 5 m (terrain.regions.0.min_bend_radius_m) x four layout seeds, each in
# shade and in full sun (1000 W/m², elevation 60 degrees): 40 runs; every path is 0.8-1.2 m wide (its width varies
# along it), with seeded patches and rocks. The seeds here are evaluation seeds (201-204):
# nothing was tuned on them (development used seed 1). Every run uses the laser head
# that sees the stripe in both lights: three stripes at 50 mW behind a 10 nm band-pass
# filter (docs/studies.md: 99 % of rows in full sun, 97 % in shade). KNOWN PROBLEM
# (docs/navigation.md, "Benchmark"): the filter is in front of the survey camera too, and
# in shade it leaves a dark red image without colour, so the robot finds no patch and
# rotates in place; the shade half needs the unfiltered head (a second camera, or a
# filter that swings out for surveys), which this grid cannot pair with the light.
# Scores per run:
# navigation.distance_followed_m (success: >= 10 m without leaving the path, i.e.
# navigation.reached_path_end), navigation.cross_track_error_mean_m,
# survey.traversable_pixel_accuracy (CSC, roughness + colour) and
# survey.baseline_traversable_pixel_accuracy (the OpenCV graph baseline on the same
# mosaics).
#   nice roughscan sweep scenarios/sweeps/navigation_layouts.yaml --out out/nav_layouts --jobs 2
base: ../navigation_layout.yaml
name: navigation_layouts
seeds: [201, 202, 203, 204]
set:
  sensor.laser.power_mw: 50
  sensor.laser.stripes: 3
  sensor.camera.bandpass_nm: 10
  lighting.sun.elevation_deg: 60
axes:
  terrain.regions.0.min_bend_radius_m: [1, 2, 3, 4, 5]
  lighting.sun.irradiance_w_m2: [0, 1000]
