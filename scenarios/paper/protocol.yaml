# The reproduction protocol of `refshape reproduce` (docs/protocol.md; the format:
# experiments/reproduce/protocol.h). Declared before anything runs: which runs are made, which reading
# of the paper's words each claim compares (one primary, argued from the text; the others beside it),
# the one calibration, the declared unknowns and their bands, and every rule with its tolerance.
# Numbers are SI (N, m, s). A reading or a tolerance is never chosen after seeing which one passes.

# ---- Stages: the sweeps, in run order (files beside this one) --------------------------------------
stages:
  - name: fig4_k
    sweep: fig4_k.yaml
    replicates: 3
    full_replicates: 10
    band:                                  # default scope: the trend's low end and plateau only
      strategy.shaper.k: [5, 500]
  - name: fig5_ko
    sweep: fig5_ko.yaml
    replicates: 3
    full_replicates: 10
    band:
      strategy.shaper.ko: [5, 500]
  - name: fig6_human
    sweep: fig6_human.yaml
    replicates: 3
    full_replicates: 10
    calibrated: true
    band: {}                               # every point (both speeds)
  - name: strategies
    sweep: strategies.yaml
  - name: pareto
    sweep: pareto.yaml

# ---- Calibration: the one fit, on the 0.1 m/s human contact only -----------------------------------
calibration:
  sweep: calibrate_forearm.yaml
  targets: [fig6.force.v0.1, fig6.disp.v0.1]
  objective: sum_sq_log_error
  applies_to: [fig6_human]

# ---- Declared unknowns: a band each (one at a time, the rest nominal) ------------------------------
unknowns:
  - name: sensor_delay
    key: sensor.delay
    nominal: 0.005
    low: 0.0
    high: 0.030
    stages: [fig4_k, fig5_ko, fig6_human]
    source: "not published for the OptoForce/Shadow driver chain; 0-30 ms covers USB polling and ROS transport"
  - name: dome_stiffness
    key: sensor.dome_stiffness
    nominal: 2.0e4
    low: 1.0e4
    high: 4.0e4
    stages: [fig4_k, fig5_ko, fig6_human]
    source: "docs/models.md: OptoForce dome, estimate"
  - name: wood_stiffness
    key: obstacle.box.stiffness
    nominal: 5.0e5
    low: 1.0e5
    high: 2.0e6
    stages: [fig4_k, fig5_ko]
    source: "docs/models.md: wooden surface, estimate"
  - name: forearm_support
    key: obstacle.forearm.mount_stiffness
    nominal: 4.0e4
    low: 1.0e4
    high: 1.0e5
    stages: [fig6_human]
    source: "docs/models.md: ISO/TS 15066 lower-arm effective stiffness, estimate"
  - name: finger_stiffness
    key: hand.finger_stiffness
    with: {hand.fingers: compliant}
    nominal: 10
    low: 2.5
    high: 40
    stages: [fig4_k, fig5_ko, fig6_human]
    in_default: false                      # compliant fingers cost ~6x a run: --full only
    source: "docs/models.md: Hand-Lite joint stiffness, estimate (the nominal run keeps the fingers frozen)"

# ---- Claims, in report order ------------------------------------------------------------------------
claims:
  - id: fig4.force.v0.1
    figure: "Fig. 4"
    claim: "reducing k tends to minimizing the maximum contact force"
    quantity: "maximum contact force, high-k plateau minus low-k end (wood, 0.1 m/s)"
    role: trend
    stage: fig4_k
    where: {trajectory.contact_velocity: 0.1}
    trend: {axis: strategy.shaper.k, low_end: [5], plateau: [500], direction: 1, min_effect: 0.05}
    readings:
      - metric: peak_force_measured
        primary: true
        argument: "the paper's forces are what its fingertip sensors reported; 'maximum contact force' names no axis: the norm"
      - metric: peak_force_measured_any_axis
      - metric: peak_force_true_sensors
  - id: fig4.disp.v0.1
    figure: "Fig. 4"
    claim: "[reducing k] increases the after contact displacement"
    quantity: "maximum after-contact displacement, high-k plateau minus low-k end (wood, 0.1 m/s)"
    role: trend
    stage: fig4_k
    where: {trajectory.contact_velocity: 0.1}
    trend: {axis: strategy.shaper.k, low_end: [5], plateau: [500], direction: -1, min_effect: 0.05}
    readings:
      - metric: disp_3d_from_detect
        primary: true
        argument: "'after contact displacement ... the probability of after contact collision': how far the robot travels, in any direction, once it reacts"
      - metric: disp_normal_from_detect
        magnitude: true
      - metric: disp_normal_from_touch
        magnitude: true
      - metric: penetration_max
  - id: fig6.force.v0.1
    figure: "Fig. 6"
    claim: "the maximum after contact forces experienced are kept low, not exceeding 0.76N ... in any direction at 0.1m/s"
    quantity: "peak measured force, largest single axis (human, 0.1 m/s)"
    role: calibration
    stage: fig6_human
    where: {trajectory.contact_velocity: 0.1}
    paper: 0.76
    tolerance: 0.15
    readings:
      - metric: peak_force_measured_any_axis
        primary: true
        argument: "'in any direction': the largest single axis; the paper's numbers are what its sensors reported"
      - metric: peak_force_measured
      - metric: peak_force_true_sensors_any_axis
  - id: fig6.disp.v0.1
    figure: "Fig. 6"
    claim: "The maximum after contact displacements recorded are 0.0107m ... for contact velocities 0.1m/s"
    quantity: "maximum after-contact displacement (human, 0.1 m/s)"
    role: calibration
    stage: fig6_human
    where: {trajectory.contact_velocity: 0.1}
    paper: 0.0107
    tolerance: 0.25
    readings:
      - metric: disp_3d_from_detect
        primary: true
        argument: "as for Fig. 4: the travel after the reaction starts, in any direction"
      - metric: disp_normal_from_detect
        magnitude: true
      - metric: disp_normal_from_touch
        magnitude: true
      - metric: disp_lateral_from_detect
      - metric: penetration_max
  - id: fig6.force.v0.3
    figure: "Fig. 6"
    claim: "the maximum after contact forces experienced are kept low, not exceeding ... 1.64N in any direction at ... 0.3m/s"
    quantity: "peak measured force, largest single axis (human, 0.3 m/s)"
    role: prediction
    stage: fig6_human
    where: {trajectory.contact_velocity: 0.3}
    paper: 1.64
    tolerance: 0.15
    readings:
      - metric: peak_force_measured_any_axis
        primary: true
        argument: "as at 0.1 m/s"
      - metric: peak_force_measured
      - metric: peak_force_true_sensors_any_axis
  - id: fig6.disp.v0.3
    figure: "Fig. 6"
    claim: "The maximum after contact displacements recorded are ... 0.0221m for contact velocities ... 0.3m/s"
    quantity: "maximum after-contact displacement (human, 0.3 m/s)"
    role: prediction
    stage: fig6_human
    where: {trajectory.contact_velocity: 0.3}
    paper: 0.0221
    tolerance: 0.25
    readings:
      - metric: disp_3d_from_detect
        primary: true
        argument: "as at 0.1 m/s"
      - metric: disp_normal_from_detect
        magnitude: true
      - metric: disp_normal_from_touch
        magnitude: true
      - metric: disp_lateral_from_detect
      - metric: penetration_max
  - id: pareto.k50.ko50
    figure: "Figs. 4-5"
    claim: "a very good compromise is achieved for k = 50 ... the almost optimal value being ko = 50"
    quantity: "normalised distance of (k, ko) = (50, 50) to the Pareto front of the (k, ko) grid (wood, 0.1 m/s)"
    role: trend
    stage: pareto
    where: {}
    pareto:
      point: {strategy.shaper.k: 50, strategy.shaper.ko: 50}
      force_metric: peak_force_measured
      displacement_metric: disp_3d_from_detect
      max_distance: 0.10
    readings:
      - metric: peak_force_measured
        primary: true
        argument: "the compromise of Figs. 4-5 between their two quantities, read as there"
