#set backend=replay:rec
#set sensor.camera=3
backend: hw
terrain:
  base:
    type: heightmap
    file: missing.png
