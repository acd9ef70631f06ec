# The transfer matrix of docs/templates.md: `roughscan templates transfer` (not
# `roughscan sweep`: a condition is a bundle of keys, so the plan lists them). For every
# condition A below, templates from the build seeds in A alone; plus the mixed-condition
# templates of `mixed` (its own conditions and seeds); each classifies the eval seeds'
# signatures in every condition B, with roughness + colour and roughness only, for every
# signature form. Table: scripts/template_transfer_table.py.
#
#   roughscan templates transfer scenarios/sweeps/template_transfer.yaml --out out/transfer
#   /usr/bin/python3 scripts/template_transfer_table.py out/transfer
#
# Seeds: templates 900001 (single conditions) and the mixed plan's 900001-900006; eval
# seeds 800001 (development: template_transfer_dev.yaml), 800002 (evaluation) and the fresh
# evaluation seed 800003 of session 10 (`--eval-seeds 800003` replaces the list below).
base: ../templates.yaml
frames: 60
seeds: [900001]
eval_seeds: [800002]
mixed: ../plans/templates_mixed.yaml
conditions:
  - {name: shade}
  - name: sun300
    set: {lighting.sun.irradiance_w_m2: 300, sensor.laser.power_mw: 50}
  - name: sun1000_filter
    set: {lighting.sun.irradiance_w_m2: 1000, sensor.laser.power_mw: 50, sensor.camera.bandpass_nm: 10}
  - name: low_sun_elev20
    set: {lighting.sun.irradiance_w_m2: 600, lighting.sun.elevation_deg: 20, sensor.laser.power_mw: 50}
  - name: head120
    head_height_scale: 1.2
  - name: target025
    set: {sensor.camera.exposure_control.target: 0.25}
