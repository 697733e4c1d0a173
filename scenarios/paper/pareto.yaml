# The (k, ko) grid behind the Pareto figure: peak force vs after-contact displacement, wooden surface,
# 0.1 m/s; k = ko = 50 is on the grid. k spans the yield's transition as in fig4_k.yaml (plus 100);
# ko spans the latch's transition as in fig5_ko.yaml and goes on past its saturation (the switch
# completes within one or two ticks from ko ~ 200 on; 1000 shows that nothing changes beyond), so
# that the front's knee is inside the grid (docs/protocol.md "Pareto"). 7 x 7 = 49 points.
base: ../wood_contact.yaml
mode: grid
set: {duration: 4.0, record.pose_rate: 0, record.decimation: 10}
axes:
  - key: strategy.shaper.k
    values: [10, 20, 50, 100, 200, 500, 2000]
  - key: strategy.shaper.ko
    values: [0.5, 2, 5, 20, 50, 200, 1000]
