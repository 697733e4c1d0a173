# The (k, ko) grid behind the Pareto figure: peak force vs after-contact displacement, wooden surface,
# 0.1 m/s; k = ko = 50 is on the grid.
base: ../wood_contact.yaml
mode: grid
set: {duration: 4.0, record.pose_rate: 0, record.decimation: 10}
axes:
  - key: strategy.shaper.k
    range: {from: 5, to: 500, count: 7, scale: log}
  - key: strategy.shaper.ko
    range: {from: 5, to: 500, count: 7, scale: log}
