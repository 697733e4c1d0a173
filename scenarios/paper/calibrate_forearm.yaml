# The protocol's one calibration (scenarios/paper/protocol.yaml, docs/protocol.md "Calibration"): the
# forearm's soft tissue against the paper's 0.1 m/s human-contact numbers (peak force 0.76 N in any
# direction, after-contact displacement 0.0107 m), the objective sum_sq_log_error of the two targets'
# primary readings; the chosen point is then set in fig6_human, whose 0.3 m/s runs are predictions.
# The parameters are the tissue's L-grade ones, each over its whole range in docs/models.md "Human
# forearm proxy" and no further: skin_stiffness k0 25-250 N/m, skin_damping c 1-20 N*s/m,
# skin_stiffening n 0.5-2. Not calibrated: tissue_thickness (an M-grade measurement, 25 mm) and
# mount_stiffness (measured not to matter at these forces: a declared unknown instead). 4 x 3 x 3 = 36.
base: ../human_contact.yaml
mode: grid
set: {duration: 4.0, record.pose_rate: 0, record.decimation: 10, trajectory.contact_velocity: 0.1}
axes:
  - key: obstacle.forearm.skin_stiffness
    range: {from: 25, to: 250, count: 4, scale: log}
  - key: obstacle.forearm.skin_damping
    range: {from: 1, to: 20, count: 3, scale: log}
  - key: obstacle.forearm.skin_stiffening
    values: [0.5, 1, 2]
