#--set strategy.type=admittance
#--set obstacle.forearm.motion.velocity=[0, 0.01, 0]
#--set trajectory.duration=2.5
seed: 7
duration: 1.5
robot: ../robots/lwr4plus_shadow_lite/profile.yaml
trajectory: {start: [-0.852, 0.094, 0.501], end: [-0.852, -0.1, 0.501], contact_velocity: 0.3}
obstacle:
  type: forearm
  forearm: {center: [-0.852, -0.05, 0.45], rpy: [0, 1.5708, 0], radius: 0.04, length: 0.25, mass: 1.5}
strategy:
  type: impedance
  impedance: {m: [1, 1, 2], d: 40, k: 300}
