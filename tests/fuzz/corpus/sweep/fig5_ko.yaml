# Fig. 5: the same vs ko (log-spaced 5..500, 50 included) at k = 50.
base: ../wood_contact.yaml
mode: grid
set: {duration: 4.0, record.pose_rate: 0, record.decimation: 5, strategy.shaper.k: 50}
axes:
  - key: trajectory.contact_velocity
    values: [0.1, 0.2]
  - key: strategy.shaper.ko
    range: {from: 5, to: 500, count: 9, scale: log}
