# Build plan of the mixed-condition template database (docs/templates.md, "Conditions"):
# the base scenario (templates.yaml: the paper's head in the shade) run per surface class
# and template seed in each condition below; the database pools the signatures of all of
# them and records the conditions. The mix spans sun levels and elevations, the band-pass
# filter with a strong laser, exposure targets, head height +-20 % and jitter. None of the
# transfer matrix's test conditions (scenarios/sweeps/template_transfer.yaml) is in it
# except the shade itself.
#
#   roughscan templates build scenarios/plans/templates_mixed.yaml --out assets/templates/surfaces_mixed.yaml
#
# The default database of surface_survey.yaml and dirt_path_crossing.yaml (docs/templates.md,
# "What ships").
base: ../templates.yaml
frames: 60
seeds: [900001]
# Each condition but the shade runs its own template seed (another terrain of every class):
# the templates then hold the terrain's variation as well as the light's, and leaving one
# condition out in the calibration leaves its terrain out too.
conditions:
  - {name: shade}
  - name: sun150_head120
    seeds: [900002]
    set: {lighting.sun.irradiance_w_m2: 150, sensor.laser.power_mw: 30}
    head_height_scale: 1.2
  - name: sun600_elev60
    seeds: [900003]
    set: {lighting.sun.irradiance_w_m2: 600, lighting.sun.elevation_deg: 60, sensor.laser.power_mw: 50}
  - name: sun800_filter
    seeds: [900004]
    set: {lighting.sun.irradiance_w_m2: 800, sensor.laser.power_mw: 50, sensor.camera.bandpass_nm: 10}
  - name: sun450_elev25_target025
    seeds: [900005]
    set: {lighting.sun.irradiance_w_m2: 450, lighting.sun.elevation_deg: 25, sensor.laser.power_mw: 50,
          sensor.camera.exposure_control.target: 0.25}
  - name: shade_head80_target060_jitter
    seeds: [900006]
    set: {sensor.camera.exposure_control.target: 0.6, platform.jitter.vertical_std_m: 0.0005,
          platform.jitter.pitch_std_deg: 0.2}
    head_height_scale: 0.8
