base: ../wood_contact.yaml
set:
  record.pose_rate:
cases:
  a:
  b: {strategy.type: }
  c:
    strategy..type: stop
axes:
  - key: seed
    values:
      - 1
      -
