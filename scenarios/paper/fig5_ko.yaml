# Fig. 5: the same vs ko at k = 50. The ko values span the latch's transition: the switch completes
# (z reaches delta = 1) 1-3 ms after detection at ko = 50 but only after the first contact has ended at
# ko <= 1, whose 12-14 ms after detection it equals near ko = 2-5 (docs/protocol.md "Figs. 4 and 5").
# 50 is on the grid.
base: ../wood_contact.yaml
mode: grid
set: {duration: 4.0, record.pose_rate: 0, record.decimation: 5, strategy.shaper.k: 50}
axes:
  - key: trajectory.contact_velocity
    values: [0.1, 0.2]
  - key: strategy.shaper.ko
    values: [0.5, 1, 2, 5, 20, 50]
