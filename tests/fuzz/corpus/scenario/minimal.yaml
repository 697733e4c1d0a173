strategy: {type: stop}
physics: {dt: 0.002}
