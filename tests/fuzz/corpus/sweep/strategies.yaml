# The strategy comparison: every strategy on the wooden surface and on the forearm at 0.1/0.2/0.3 m/s,
# the obstacle left in place after the first touch (re-contacts count).
base: comparison_base.yaml
mode: grid
set: {duration: 4.0, record.pose_rate: 0, record.decimation: 5}
axes:
  - key: obstacle.type
    values: [box, forearm]
  - key: trajectory.contact_velocity
    values: [0.1, 0.2, 0.3]
  - key: strategy.type
    values: [shaper, none, stop, float, reflex, admittance, impedance, retract]
