# Fig. 4: peak contact force and after-contact displacement vs k (log-spaced 5..500, 50 included) at
# ko = 50, wooden surface, contact velocity 0.1 and 0.2 m/s.
base: ../wood_contact.yaml
mode: grid
set: {duration: 4.0, record.pose_rate: 0, record.decimation: 5, strategy.shaper.ko: 50}
axes:
  - key: trajectory.contact_velocity
    values: [0.1, 0.2]
  - key: strategy.shaper.k
    range: {from: 5, to: 500, count: 9, scale: log}
