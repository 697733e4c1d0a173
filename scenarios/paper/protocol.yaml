# The reproduction protocol of `refshape reproduce` (docs/protocol.md; the format:
# experiments/reproduce/protocol.h). Declared before anything runs: which runs are made, which reading
# of the paper's words each claim compares (one primary, argued from the text; the others beside it),
# the one calibration, the declared unknowns and their bands, and every rule with its tolerance.
# Numbers are SI (N, m, s). A reading or a tolerance is never chosen after seeing which one passes.

# ---- Stages: the sweeps, in run order (files beside this one) --------------------------------------
# Run count of the default scope (docs/protocol.md "Budget"): calibration 81; fig4_k 6 k x 2 speeds x 3
# seeds = 36, its band 3 unknowns x 2 ends x 4 k x 2 speeds = 48; fig5_ko the same 36 + 48; fig6_human
# 2 x 3 = 6, its band 4 x 2 x 2 = 16; the engine (one other value) 8 + 8 + 2; strategies 48; pareto 49: 386 runs.
stages:
  - name: fig4_k
    sweep: fig4_k.yaml
    replicates: 3
    full_replicates: 10
    band:                                  # default scope: the trend's low end and plateau only
      strategy.shaper.k: [10, 20, 500, 2000]
  - name: fig5_ko
    sweep: fig5_ko.yaml
    replicates: 3
    full_replicates: 10
    band:
      strategy.shaper.ko: [0.5, 1, 20, 50]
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
# The forearm's viscoelastic tissue (E0, n, alpha over their docs/models.md ranges) on a 9 x 3 x 3 grid;
# not its relaxation time nor the sensor delay (declared band unknowns, not calibrated), the tissue
# thickness (M-grade, measured) or the mount (no effect at these forces: a declared unknown).
calibration:
  sweep: calibrate_forearm.yaml
  targets: [fig6.force.v0.1, fig6.disp.v0.1]
  objective: sum_sq_log_error
  # Only points where the paper's behaviour holds on the forearm (the bounds of these claims, below):
  # a point whose latch stalls, whose robot creeps into the arm or does not stop cannot be chosen.
  admissible: [behaviour.yield.human, behaviour.stop.human, behaviour.latch.human, behaviour.creep.human,
               behaviour.c1.human.v0.1]
  applies_to: [fig6_human]

# ---- Declared unknowns: a band each (one at a time, the rest nominal) ------------------------------
unknowns:
  - name: sensor_delay
    key: sensor.delay
    nominal: 0.005
    low: 0.0
    high: 0.030
    stages: [fig4_k, fig5_ko, fig6_human]
    source: "docs/models.md (OptoForce sensors, L): the transport from the sensor's sample to the controller is not published; 0 to three periods of the driver's default 100 Hz rate (one to three buffered packets plus the USB and ROS transport of the paper's set-up)"
  - name: dome_stiffness
    key: sensor.dome_stiffness
    nominal: 2.0e4
    low: 1.3e4
    high: 4.0e4
    stages: [fig4_k, fig5_ko, fig6_human]
    source: "docs/models.md (OptoForce sensors, L): the fingertip units' normal stiffness is not published; 1.3e4-4e4 N/m is its estimate (the datasheet's 200 N unit, 1.67e5 N/m normal and 1.33e4 N/m across, bounds the scale)"
  - name: wood_stiffness
    key: obstacle.box.stiffness
    nominal: 5.0e5
    low: 2.4e5
    high: 9.0e5
    stages: [fig4_k, fig5_ko]
    source: "docs/models.md (wooden surface, L): a Hertz contact of the 10 mm dome on wood across the grain, E = 0.5-1 GPa, gives 2.4e5-9e5 N/m"
  - name: forearm_support
    key: obstacle.forearm.mount_stiffness
    nominal: 4.0e4
    low: 300
    high: 4.0e4
    stages: [fig6_human]
    source: "docs/models.md (human forearm proxy): high end the ISO/TS 15066 lower-arm K = 40 N/mm (H for the number: the stiffness of a clamped collision, the stiffest support); low end a relaxed arm held in the air, whose static endpoint stiffness is a few hundred N/m (Mussa-Ivaldi, Hogan, Bizzi, J. Neurosci. 5 (1985) 2732)"
  - name: tissue_relaxation_time
    key: obstacle.forearm.skin_relaxation_time
    nominal: 0.67
    low: 0.05
    high: 8.93
    stages: [fig6_human]
    source: "docs/models.md (human forearm proxy, M): the QLV time constant of in-vivo indentation of lower-limb soft tissue, 0.05-8.93 s over subjects, sites and postures (Zheng & Mak, J. Biomech. Eng. 121 (1999) 330); the nominal is the range's geometric middle; not calibrated (the two targets cannot fix it)"
  - name: engine
    key: physics.engine
    nominal: bullet
    values: [bullet, mujoco]
    stages: [fig4_k, fig5_ko, fig6_human]
    source: "docs/simulator.md (Two engines, Conformance): the physics engine is the model's unknown, not the robot's; the same world, contact stiffness and damping in SI and tissue law on MuJoCo's plant, so a claim that holds on Bullet alone is a property of one engine's contact solver, not of the law"
  - name: finger_stiffness
    key: hand.finger_stiffness
    with: {hand.fingers: compliant, physics.bullet.substeps: 3}
    nominal: 10
    low: 2.5
    high: 40
    stages: [fig4_k, fig5_ko, fig6_human]
    in_default: false                      # compliant fingers cost 4-6x a run: --full only
    source: "docs/models.md (Hand-Lite compliant fingers, L): the 2 N*m effort limit reached at 0.05-0.8 rad; both ends run compliant fingers with 3 substeps (the plant refuses 2 at 40 N*m/rad: (h^2 K + 2 h D) / I = 1.17 on mfj4); the nominal run keeps the fingers frozen"

# ---- Claims, in report order ------------------------------------------------------------------------
# Trends (docs/protocol.md "Figs. 4 and 5"): the low end and the plateau are the axis values on either
# side of the transition (Fig. 4: the yield's time constant k / K_c, K_c = 1.92e4 N/m, against the
# first contact's 12-14 ms after detection; Fig. 5: the latch's completion time against the same);
# min_effect 0.15: above the largest relative difference measured between two points of one saturated
# group (13.6 %), so that a difference the saturation itself makes cannot pass as the paper's trend.
claims:
  - id: fig4.force.v0.1
    figure: "Fig. 4"
    claim: "reducing k tends to minimizing the maximum contact force"
    quantity: "maximum contact force, high-k end (k 500, 2000) minus low-k end (k 10, 20) (wood, 0.1 m/s)"
    role: trend
    stage: fig4_k
    where: {trajectory.contact_velocity: 0.1}
    trend: {axis: strategy.shaper.k, low_end: [10, 20], plateau: [500, 2000], direction: 1, min_effect: 0.15}
    readings:
      - metric: peak_force_measured
        primary: true
        argument: "'Both the maximum contact force and the after contact displacement ... are recorded': the paper's forces are what its fingertip sensors reported (the measured force); 'maximum contact force' names no axis, and the contact is along the surface's normal: the norm"
      - metric: peak_force_measured_any_axis
      - metric: peak_force_true_sensors
  - id: fig4.disp.v0.1
    figure: "Fig. 4"
    claim: "[reducing k] increases the after contact displacement"
    quantity: "maximum after-contact displacement, high-k end (k 500, 2000) minus low-k end (k 10, 20) (wood, 0.1 m/s)"
    role: trend
    stage: fig4_k
    where: {trajectory.contact_velocity: 0.1}
    trend: {axis: strategy.shaper.k, low_end: [10, 20], plateau: [500, 2000], direction: -1, min_effect: 0.15}
    readings:
      - metric: disp_normal_from_touch
        magnitude: true
        primary: true
        argument: "'the after contact displacement experienced', 'increasing in this way the probability of after contact collision': from the contact (the first touch: where the recorded force leaves zero), not its detection (an event inside the law); along the one commanded axis, the surface's normal; the extreme of largest magnitude, unsigned as the paper's number (docs/protocol.md Readings)"
      - metric: disp_3d_from_detect
      - metric: disp_normal_from_detect
        magnitude: true
      - metric: penetration_max
  - id: fig4.force.v0.2
    figure: "Fig. 4"
    claim: "reducing k tends to minimizing the maximum contact force"
    quantity: "maximum contact force, high-k end (k 500, 2000) minus low-k end (k 10, 20) (wood, 0.2 m/s)"
    role: trend
    stage: fig4_k
    where: {trajectory.contact_velocity: 0.2}
    trend: {axis: strategy.shaper.k, low_end: [10, 20], plateau: [500, 2000], direction: 1, min_effect: 0.15}
    readings:
      - metric: peak_force_measured
        primary: true
        argument: "as for Fig. 4 at 0.1 m/s: the recorded (measured) maximum contact force, the norm"
      - metric: peak_force_measured_any_axis
      - metric: peak_force_true_sensors
  - id: fig4.disp.v0.2
    figure: "Fig. 4"
    claim: "[reducing k] increases the after contact displacement"
    quantity: "maximum after-contact displacement, high-k end (k 500, 2000) minus low-k end (k 10, 20) (wood, 0.2 m/s)"
    role: trend
    stage: fig4_k
    where: {trajectory.contact_velocity: 0.2}
    trend: {axis: strategy.shaper.k, low_end: [10, 20], plateau: [500, 2000], direction: -1, min_effect: 0.15}
    readings:
      - metric: disp_normal_from_touch
        magnitude: true
        primary: true
        argument: "as for Fig. 4 at 0.1 m/s: from the first touch, along the normal, the extreme in magnitude"
      - metric: disp_3d_from_detect
      - metric: disp_normal_from_detect
        magnitude: true
      - metric: penetration_max
  - id: fig5.force.v0.1
    figure: "Fig. 5"
    claim: "the reduction of ko affects negatively both the maximum contact force and the maximum after contact displacement"
    quantity: "maximum contact force, ko plateau (20, 50) minus low-ko end (0.5, 1) (wood, 0.1 m/s)"
    role: trend
    stage: fig5_ko
    where: {trajectory.contact_velocity: 0.1}
    trend: {axis: strategy.shaper.ko, low_end: [0.5, 1], plateau: [20, 50], direction: -1, min_effect: 0.15}
    readings:
      - metric: peak_force_measured
        primary: true
        argument: "as for Fig. 4 (the experiment 'is repeated', so the same recorded quantity): the measured maximum contact force, the norm"
      - metric: peak_force_measured_any_axis
      - metric: peak_force_true_sensors
  - id: fig5.disp.v0.1
    figure: "Fig. 5"
    claim: "the reduction of ko affects negatively both the maximum contact force and the maximum after contact displacement"
    quantity: "maximum after-contact displacement, ko plateau (20, 50) minus low-ko end (0.5, 1) (wood, 0.1 m/s)"
    role: trend
    stage: fig5_ko
    where: {trajectory.contact_velocity: 0.1}
    trend: {axis: strategy.shaper.ko, low_end: [0.5, 1], plateau: [20, 50], direction: -1, min_effect: 0.15}
    readings:
      - metric: disp_normal_from_touch
        magnitude: true
        primary: true
        argument: "as for Fig. 4 at 0.1 m/s: from the first touch, along the normal, the extreme in magnitude"
      - metric: disp_3d_from_detect
      - metric: disp_normal_from_detect
        magnitude: true
      - metric: penetration_max
  - id: fig5.force.v0.2
    figure: "Fig. 5"
    claim: "the reduction of ko affects negatively both the maximum contact force and the maximum after contact displacement"
    quantity: "maximum contact force, ko plateau (20, 50) minus low-ko end (0.5, 1) (wood, 0.2 m/s)"
    role: trend
    stage: fig5_ko
    where: {trajectory.contact_velocity: 0.2}
    trend: {axis: strategy.shaper.ko, low_end: [0.5, 1], plateau: [20, 50], direction: -1, min_effect: 0.15}
    readings:
      - metric: peak_force_measured
        primary: true
        argument: "as for Fig. 4 (the experiment 'is repeated', so the same recorded quantity): the measured maximum contact force, the norm"
      - metric: peak_force_measured_any_axis
      - metric: peak_force_true_sensors
  - id: fig5.disp.v0.2
    figure: "Fig. 5"
    claim: "the reduction of ko affects negatively both the maximum contact force and the maximum after contact displacement"
    quantity: "maximum after-contact displacement, ko plateau (20, 50) minus low-ko end (0.5, 1) (wood, 0.2 m/s)"
    role: trend
    stage: fig5_ko
    where: {trajectory.contact_velocity: 0.2}
    trend: {axis: strategy.shaper.ko, low_end: [0.5, 1], plateau: [20, 50], direction: -1, min_effect: 0.15}
    readings:
      - metric: disp_normal_from_touch
        magnitude: true
        primary: true
        argument: "as for Fig. 4 at 0.1 m/s: from the first touch, along the normal, the extreme in magnitude"
      - metric: disp_3d_from_detect
      - metric: disp_normal_from_detect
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
        argument: "'not exceeding 0.76N ... in any direction': no one direction of the force profile Fig. 6 pictures exceeds it, so the largest single axis; the profile is what the fingertip sensors recorded (the measured force)"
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
      - metric: disp_normal_from_touch
        magnitude: true
        primary: true
        argument: "'The maximum after contact displacements recorded': as for Figs. 4-5, from the first touch, along the normal, the extreme in magnitude"
      - metric: disp_3d_from_detect
      - metric: disp_normal_from_detect
        magnitude: true
      - metric: disp_lateral_from_detect
      - metric: penetration_max
      - metric: tissue_depth_max
      - metric: dome_compression_max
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
      - metric: disp_normal_from_touch
        magnitude: true
        primary: true
        argument: "'The maximum after contact displacements recorded': as for Figs. 4-5, from the first touch, along the normal, the extreme in magnitude"
      - metric: disp_3d_from_detect
      - metric: disp_normal_from_detect
        magnitude: true
      - metric: disp_lateral_from_detect
      - metric: penetration_max
      - metric: tissue_depth_max
      - metric: dome_compression_max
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
        argument: "'a very good compromise': between the two quantities of Figs. 4-5 (force against displacement), each read as its primary reading there"
# Behaviour after the detection (docs/protocol.md "Behaviour"): what Section III says the law does once
# it has detected a contact, judged on every run (every seed, both speeds) at the paper's k = ko = 50,
# on wood (fig5_ko at ko = 50: k = 50 there, and its band runs ko = 50) and on the forearm (fig6_human).
# Each reading has a bound that every run must meet. The length bounds are 1 mm: a tenth of the
# smallest after-contact displacement the paper reports (0.0107 m), so that what the law says is zero
# cannot move a displacement reading by more than 40 % of its 25 % tolerance; the yield's floor is the
# law's smallest commanded yield (one 10 ms sensor sample at the threshold: fth 0.01 s / k = 0.1 mm); the
# latch's time is delta / (ko fth) = 40 ms (the completion under a force that stays at the threshold);
# the velocity jumps' bound is the contact speed, the whole step of a reaction switched in at once (what
# Corollary 1's C1 switch is there to avoid): one C1 claim per speed.
  - id: behaviour.yield.wood
    figure: "Sec. III"
    claim: "owing to (2) - (4), the direction of sd(t) is along the direction of the interaction force F(t), thus introducing the desirable compliant behaviour"
    quantity: "how far the point moves back along the force from the deepest point it reached after the detection (wood, k = ko = 50, 0.1 and 0.2 m/s)"
    role: behaviour
    stage: fig5_ko
    where: {strategy.shaper.ko: 50}
    readings:
      - metric: yield_after_detect
        primary: true
        at_least: 1.0e-4
        argument: "'a compliant robot motion in the direction of the interaction force': after the detection the point moves back, along the force, from wherever the switch's transient carried it; at least the law's smallest commanded yield (one sensor sample at fth: 0.1 mm)"
  - id: behaviour.stop.wood
    figure: "Sec. III"
    claim: "When the interaction force drops below fth, Dfn from (2) becomes zero that in turn sets to zero the desirable motion speed as dictated by (4), in which case, the robot is expected to maintain its current position"
    quantity: "the travel after the measured force has dropped below fth for good (wood, k = ko = 50, 0.1 and 0.2 m/s)"
    role: behaviour
    stage: fig5_ko
    where: {strategy.shaper.ko: 50}
    readings:
      - metric: disp_after_release
        primary: true
        at_most: 1.0e-3
        argument: "'the robot is expected to maintain its current position' once the force is below fth: the largest distance from where the point was when the gate closed for good; a run whose force never drops below fth has no value and fails"
  - id: behaviour.latch.wood
    figure: "Sec. III, eq. 5"
    claim: "Upon detection of an unintentional contact, the nominal reference trajectory sn(t) is first canceled, via the functionality of Ifi in (3) ... (5), which essentially operates as a latch, preventing zi from admitting the zero value"
    quantity: "whether the latch z stopped before completing (the switch If short of 1 with the force below fth) (wood, k = ko = 50, 0.1 and 0.2 m/s)"
    role: behaviour
    stage: fig5_ko
    where: {strategy.shaper.ko: 50}
    readings:
      - metric: latch_stalled
        primary: true
        at_most: 0
        argument: "'sn(t) is first canceled': the switch If(z) must reach 1 while the contact force drives z; a latch that stops short (the force below fth with z < delta) leaves the nominal reference a weight 1 - If > 0 with nothing to complete it"
      - metric: latch_progress_max
        at_least: 1
      - metric: latch_time
        at_most: 0.04
      - metric: latch_stall_time
        at_most: 0
  - id: behaviour.creep.wood
    figure: "Sec. III"
    claim: "the above described modification on the reference signal introduces a compliant robot motion in the direction of the interaction force, until that force becomes practically zero, where it stops moving waiting for a new command"
    quantity: "the shaped reference's advance into the obstacle while the measured force is below fth, after the detection (wood, k = ko = 50, 0.1 and 0.2 m/s)"
    role: behaviour
    stage: fig5_ko
    where: {strategy.shaper.ko: 50}
    readings:
      - metric: creep_after_detect
        primary: true
        at_most: 1.0e-3
        argument: "after the detection the law moves the reference along the force (Df != 0) or not at all (Df = 0, once If = 1): any advance of it into the obstacle while Df = 0 is the nominal reference still pulling, the creep the paper's objective O2 rules out (the robot follows it)"
  - id: behaviour.c1.wood.v0.1
    figure: "Corollary 1"
    claim: "owing to Corollary 1, the transition from sn(t) to sd(t) is bounded and sufficiently smooth (i.e., C1)"
    quantity: "the largest jump of the shaped reference's velocity over the transition, from the detection until the switch is complete (wood, k = ko = 50, 0.1 m/s)"
    role: behaviour
    stage: fig5_ko
    where: {strategy.shaper.ko: 50, trajectory.contact_velocity: 0.1}
    readings:
      - metric: ref_jump_transition
        primary: true
        at_most: 0.1
        argument: "'the transition from sn(t) to sd(t)' is the whole switch, from the detection until If = 1: no jump of sd' over it as large as the step of a reaction switched in at once at this contact speed (stop, admittance: the nominal's whole speed)"
      - metric: ref_jump_switch
        at_most: 0.1
      - metric: ref_jump_latch
        at_most: 0.1
      - metric: latch_term_jump
        at_most: 0.1
  - id: behaviour.c1.wood.v0.2
    figure: "Corollary 1"
    claim: "owing to Corollary 1, the transition from sn(t) to sd(t) is bounded and sufficiently smooth (i.e., C1)"
    quantity: "the largest jump of the shaped reference's velocity over the transition, from the detection until the switch is complete (wood, k = ko = 50, 0.2 m/s)"
    role: behaviour
    stage: fig5_ko
    where: {strategy.shaper.ko: 50, trajectory.contact_velocity: 0.2}
    readings:
      - metric: ref_jump_transition
        primary: true
        at_most: 0.2
        argument: "as on wood at 0.1 m/s"
      - metric: ref_jump_switch
        at_most: 0.2
      - metric: ref_jump_latch
        at_most: 0.2
      - metric: latch_term_jump
        at_most: 0.2
  - id: behaviour.yield.human
    figure: "Sec. III"
    claim: "owing to (2) - (4), the direction of sd(t) is along the direction of the interaction force F(t), thus introducing the desirable compliant behaviour"
    quantity: "how far the point moves back along the force from the deepest point it reached after the detection (human, 0.1 and 0.3 m/s)"
    role: behaviour
    stage: fig6_human
    where: {}
    readings:
      - metric: yield_after_detect
        primary: true
        at_least: 1.0e-4
        argument: "as on wood"
  - id: behaviour.stop.human
    figure: "Sec. III"
    claim: "When the interaction force drops below fth, Dfn from (2) becomes zero that in turn sets to zero the desirable motion speed as dictated by (4), in which case, the robot is expected to maintain its current position"
    quantity: "the travel after the measured force has dropped below fth for good (human, 0.1 and 0.3 m/s)"
    role: behaviour
    stage: fig6_human
    where: {}
    readings:
      - metric: disp_after_release
        primary: true
        at_most: 1.0e-3
        argument: "as on wood"
  - id: behaviour.latch.human
    figure: "Sec. III, eq. 5"
    claim: "Upon detection of an unintentional contact, the nominal reference trajectory sn(t) is first canceled, via the functionality of Ifi in (3) ... (5), which essentially operates as a latch, preventing zi from admitting the zero value"
    quantity: "whether the latch z stopped before completing (human, 0.1 and 0.3 m/s)"
    role: behaviour
    stage: fig6_human
    where: {}
    readings:
      - metric: latch_stalled
        primary: true
        at_most: 0
        argument: "as on wood"
      - metric: latch_progress_max
        at_least: 1
      - metric: latch_time
        at_most: 0.04
      - metric: latch_stall_time
        at_most: 0
  - id: behaviour.creep.human
    figure: "Sec. III"
    claim: "the above described modification on the reference signal introduces a compliant robot motion in the direction of the interaction force, until that force becomes practically zero, where it stops moving waiting for a new command"
    quantity: "the shaped reference's advance into the arm while the measured force is below fth, after the detection (human, 0.1 and 0.3 m/s)"
    role: behaviour
    stage: fig6_human
    where: {}
    readings:
      - metric: creep_after_detect
        primary: true
        at_most: 1.0e-3
        argument: "as on wood"
  - id: behaviour.c1.human.v0.1
    figure: "Corollary 1"
    claim: "owing to Corollary 1, the transition from sn(t) to sd(t) is bounded and sufficiently smooth (i.e., C1)"
    quantity: "the largest jump of the shaped reference's velocity over the transition, from the detection until the switch is complete (human, 0.1 m/s)"
    role: behaviour
    stage: fig6_human
    where: {trajectory.contact_velocity: 0.1}
    readings:
      - metric: ref_jump_transition
        primary: true
        at_most: 0.1
        argument: "as on wood at 0.1 m/s"
      - metric: ref_jump_switch
        at_most: 0.1
      - metric: ref_jump_latch
        at_most: 0.1
      - metric: latch_term_jump
        at_most: 0.1
  - id: behaviour.c1.human.v0.3
    figure: "Corollary 1"
    claim: "owing to Corollary 1, the transition from sn(t) to sd(t) is bounded and sufficiently smooth (i.e., C1)"
    quantity: "the largest jump of the shaped reference's velocity over the transition, from the detection until the switch is complete (human, 0.3 m/s)"
    role: behaviour
    stage: fig6_human
    where: {trajectory.contact_velocity: 0.3}
    readings:
      - metric: ref_jump_transition
        primary: true
        at_most: 0.3
        argument: "as on wood at 0.1 m/s"
      - metric: ref_jump_switch
        at_most: 0.3
      - metric: ref_jump_latch
        at_most: 0.3
      - metric: latch_term_jump
        at_most: 0.3
