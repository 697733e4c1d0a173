strategy: {type: stop}
physics:
  dt: 0.002
  gravity: 9.81
  dt: 0.001
