#set lighting.sun.irradiance_w_m2=800
#set processing.scales_m=[0.01, 0.1]
#set terrain.regions.0.surface=gravel
name: overrides
frames: 5
terrain:
  base: {type: gravel}
  regions:
    - {type: strip, surface: mulch, x_from_m: 0.2, x_to_m: 0.6}
    - {type: patch, surface: grass, center_m: [1.0, 0.0], radius_m: 0.3}
    - {type: path, surface: dirt, width_m: 0.4, amplitude_m: 0.5, wavelength_m: 4}
