# Fig. 4: peak contact force and after-contact displacement vs k at ko = 50, wooden surface, contact
# velocity 0.1 and 0.2 m/s. The k values span the transition of the yield's time constant k / K_c
# (K_c = 1.92e4 N/m, the dome and wood in series) across the first contact's 12-14 ms after detection:
# 0.5 ms at k = 10 to 104 ms at k = 2000 (docs/protocol.md "Figs. 4 and 5"). 50 is on the grid.
base: ../wood_contact.yaml
mode: grid
set: {duration: 4.0, record.pose_rate: 0, record.decimation: 5, strategy.shaper.ko: 50}
axes:
  - key: trajectory.contact_velocity
    values: [0.1, 0.2]
  - key: strategy.shaper.k
    values: [10, 20, 50, 200, 500, 2000]
