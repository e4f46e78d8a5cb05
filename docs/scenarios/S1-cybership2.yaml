# shoal scenario file. Every field is written out; delete any to take its default.
# Frames: {I} is NED (x North, y East, metres); angles in degrees clockwise from North.
name: "S1-cybership2"
title: "S1 on a second hull: CyberShip II (Skjetne, Smogeli and Fossen 2004) on the lawnmower at the thesis gains"
description: "The S1 mission, laws and gains (Sec. 7.1) with the vehicle model replaced by CyberShip II, the second model of core/model/vehicle_model.h (docs/vehicle-models.md). Its weak sway damping drives |v| to 0.18 m/s in the 10 m turns, and the outer loop sees the sway as an input: 1.48 m of error on the arcs against the MEDUSA 0.18 m."
dt: 0.01              # integration step (s), RK4
duration: 0          # simulated time (s); 0 = the mission's duration
output_rate: 10      # rows per second in timeseries.csv (Hz)
current: [0, 0]   # constant current Vc in {I}, [North, East] (m/s)
mission:
  start: [0, 0]     # first point [North, East] (m)
  course_deg: 90       # initial course (deg)
  speed: 0.5          # target speed along the path (m/s)
  segments:              # {line: LENGTH_m} or {arc: {radius: R_m, angle_deg: A}}, A > 0 turns right
    - line: 40
    - arc: {radius: 10, angle_deg: 180}
    - line: 40
    - arc: {radius: 10, angle_deg: -180}
    - line: 40
vehicles:
  - name: "cybership2"
    role: leader   # leader (tracks the mission), relative-position (Sec. 5.1), ranges (Sec. 5.2)
    in_current: true   # does the current act on this vehicle
    initial: {x: 0, y: -10, psi_deg: 90, u: 0, v: 0, r: 0}   # position (m), heading (deg), u v (m/s), r (rad/s)
    model:               # CyberShip II (Skjetne, Smogeli and Fossen 2004); defaults are the identified values
      {type: cybership2, m: 23.8, Iz: 1.76, x_g: 0.046, X_udot: -2, Y_vdot: -10, Y_rdot: 0, N_vdot: 0, N_rdot: -1, X_u: -0.72253, X_uu: -1.32742, X_uuu: -5.86643, Y_v: -0.88965, Y_vv: -36.47287, Y_rv: -0.805, Y_r: -7.25, Y_vr: -0.845, Y_rr: -3.45, N_v: 0.0313, N_vv: 3.95645, N_rv: 0.13, N_r: -1.9, N_vr: 0.08, N_rr: -0.75}
    thrusters: {enabled: false, arm: 0.15, max_forward: 21.6, max_reverse: 21.6}   # Sec. 3.5: tau_u = Fs + Fp, tau_r = arm (Fp - Fs) (the thesis writes Fs - Fp; thrusters.h says why); each force clipped to [-max_reverse, max_forward] N (limits inferred)
    controller:
      type: outer-inner   # outer-inner (4.11)+(4.22), full-information (4.8)+(4.22), heading-surge (6.2)-(6.5)+PID
      disturbance: exact   # d_hat: exact (pd_dot - Vc), target-velocity (pd_dot), zero
      rate: 0   # outer-loop rate (Hz), zero-order hold; 0 = continuous time
      inner_rate: 0   # inner-loop (4.22) rate (Hz); 0 = continuous
      K: [[0.5, 0], [0, 0.5]]   # symmetric positive definite (1/s)
      n: 5   # saturation scale of tanh(e'/n) (m), > 0
      delta: -0.02   # controlled-point offset (m), < 0
      k_u: 10   # inner-loop surge gain (4.22)
      k_r: 10   # inner-loop yaw-rate gain (4.22)
