# shoal scenario file. Every field is written out; delete any to take its default.
# Frames: {I} is NED (x North, y East, metres); angles in degrees clockwise from North.
name: "tt-lawnmower"
title: "S1: single-vehicle trajectory tracking on the lawnmower (thesis Sec. 7.1, Fig. 7.1)"
description: "One MEDUSA (Table 3.2) tracks a virtual target moving along the lawnmower at 0.5 m/s with 10 m turns, no current. Outer loop (4.11) with exact d, inner loop (4.22); delta = -0.02 m, K = diag(0.5, 0.5), n = 5, k_u = k_r = 10. The vehicle starts 10 m behind the target at the top-left corner, at rest (the text: the mission \"starts near the top left corner of the trajectory plots\"; the 10 m and the rest state are inferred from Fig. 7.1b, whose error axis runs to 15 m)."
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
  - name: "medusa"
    role: leader   # leader (tracks the mission), relative-position (Sec. 5.1), ranges (Sec. 5.2)
    in_current: true   # does the current act on this vehicle
    initial: {x: 0, y: -10, psi_deg: 90, u: 0, v: 0, r: 0}   # position (m), heading (deg), u v (m/s), r (rad/s)
    model:               # (3.12)-(3.13); defaults are Table 3.2 (MEDUSA)
      {m: 17, Iz: 1, X_udot: -20, Y_vdot: -30, N_rdot: -8.69, X_u: -0.2, Y_v: -50, N_r: -4.14, X_uu: -25, Y_vv: -0.01, N_rr: -6.23}
    thrusters: {enabled: false, arm: 0.15, max_forward: 21.6, max_reverse: 21.6}   # Sec. 3.5: tau_u = Fs + Fp, tau_r = arm (Fs - Fp); each force clipped to [-max_reverse, max_forward] N (limits inferred)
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
