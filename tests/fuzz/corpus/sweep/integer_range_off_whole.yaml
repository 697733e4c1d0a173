base: ../wood_contact.yaml
axes:
  - {key: seed, range: {from: 1, to: 10, count: 3}}
  - {key: physics.bullet.substeps, range: {from: 1, to: 100, count: 3, scale: log}}
  - {key: record.decimation, values: [1, 2.5]}
