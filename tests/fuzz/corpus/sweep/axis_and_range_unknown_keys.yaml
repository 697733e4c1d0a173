base: ../wood_contact.yaml
axes:
  - {key: seed, values: [1], vals: [2]}
  - key: strategy.shaper.k
    range: {from: 1, to: 2, count: 2, step: 1}
