# Check of issue 24's "defaults that work outdoors" (docs/studies.md): no exposure key set,
# a 10 nm band-pass filter, sun 0 / 300 / 600 / 1000 W/m^2 x laser 30 and 200 mW (30 mW: at
# least the laser-power study's smallest power for 95 % of rows at 1000 W/m^2) x dirt,
# gravel and rough paper, on the 10 % check's set-up (quickstart.yaml, ground fixed under
# the head: docs/roughness.md), with scenarios/outdoor.yaml's processing: rows kept down to
# confidence 0.3 (in sun the dim rows of a stone's steep or dark faces read 0.3-0.6 with
# their centre on the line; docs/design.md §6, "Dim rows in sun") and the
# occlusion correction's gain of docs/roughness.md (processing.occlusion_gain 2.0: the
# truth is the ground along the whole stripe, hidden valleys between stones included).
# Seeds: 71-73 (the file's evaluation seeds since session 10) and 111-113 (never used
# before), each run after the last change (4d9e420). 111-113 is the clean evaluation set:
# 71-73, 91-93 and 101-103 were also run at b6bbe44 / 87cbdc0, and their failures (rough
# paper: runs of faint picks, seeds 73 and 92) shaped the stray rule's seed
# (docs/studies.md). The threshold was chosen on development seeds 11-13 (0.3 / 0.4 / 0.5 /
# 0.6), the stray-row rule (core/measure/stray_rows.hpp) on 11-13 and 12; 21-23 were this
# file's seeds in session 9.
# Scores: profile.detected_fraction >= 0.95 and |roughness.relative_error| <= 0.1 at every
# scale >= 20 mm:
#   /usr/bin/python3 scripts/sweep_plots.py DIR --metric profile.detected_fraction \
#     --threshold 0.95 --no-plots
base: ../quickstart.yaml
name: outdoor_defaults
seeds: [71, 72, 73]
set:
  frames: 60
  platform.follow_terrain: false
  sensor.camera.bandpass_nm: 10
  lighting.sun.elevation_deg: 60
  processing.weak_row_confidence: 0.3
  processing.occlusion_gain: 2.0
axes:
  lighting.sun.irradiance_w_m2: [0, 300, 600, 1000]
  sensor.laser.power_mw: [30, 200]
  terrain.base.type: [dirt, gravel, rough_paper]
