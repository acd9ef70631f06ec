# 40 quickstart runs on a 2-axis grid (5 laser powers x 4 sun levels x 2 seeds): the
# check that a local sweep keeps every core busy (docs/studies.md, "Throughput").
base: ../quickstart.yaml
name: quickstart_grid
seeds: [1, 2]
axes:
  sensor.laser.power_mw: [1, 2, 5, 10, 20]
  lighting.sun.irradiance_w_m2: [0, 100, 300, 1000]
