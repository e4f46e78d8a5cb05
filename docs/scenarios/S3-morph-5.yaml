# shoal scenario file. Every field is written out; delete any to take its default.
# Frames: {I} is NED (x North, y East, metres); angles in degrees clockwise from North.
name: "morph-5"
title: "S3: five-vehicle MORPH formation, upper and lower segment (thesis Sec. 7.3, Fig. 7.4)"
description: "Vehicle 1 leads on the lawnmower at 0.5 m/s in a 0.5 m/s current towards North. Vehicles 2 and 3 follow it by relative position, (dx, dy) = (10, 0) and (20, 0). Vehicles 4 and 5 follow vehicles 2 and 3 by ranges only, with targets (0, -2) and (0, 2) in {M}, and estimate d = pd_dot - Vc with the lower-segment observer (5.43). Vehicle 2 plays the GCV: it relays the broadcasts and gives psi_M, the baseline and the disambiguation bits. The starts (3-4 m from the targets) are inferred: the text gives none, and Fig. 7.4c's error axis (to 18 m) may hint at larger start-up errors than these."
dt: 0.01              # integration step (s), RK4
duration: 0          # simulated time (s); 0 = the mission's duration
output_rate: 10      # rows per second in timeseries.csv (Hz)
current: [0.5, 0]   # constant current Vc in {I}, [North, East] (m/s)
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
  - name: "v1"
    role: leader   # leader (tracks the mission), relative-position (Sec. 5.1), ranges (Sec. 5.2)
    in_current: false   # does the current act on this vehicle
    initial: {x: 0, y: 0, psi_deg: 90, u: 0.5, v: 0, r: 0}   # position (m), heading (deg), u v (m/s), r (rad/s)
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
  - name: "v2"
    role: relative-position   # leader (tracks the mission), relative-position (Sec. 5.1), ranges (Sec. 5.2)
    in_current: true   # does the current act on this vehicle
    follows: ["v1"]   # the mission leader
    relay: ""   # the GCV: whose USBL fixes / psi_M and bits reach it ("" = own, or leader 1)
    observer: {damping: 0.7, w1: 0.7, w2: 1.4}   # two pole pairs (rad/s), (5.20)/(5.43)
    strategy: strategy-3   # strategy-3 (5.11)/(5.14); strategy-1, strategy-2 for comparison
    offset: [10, 0]   # [dx, dy]: dx behind along the leader's path, dy to its right (m)
    avoid_discontinuities: recorded-path   # Sec. 5.1.2: off (jumps at segment changes, as flown), recorded-path (shoal's), thesis (threshold and cases)
    initial: {x: -2, y: -12, psi_deg: 90, u: 0.5, v: 0, r: 0}   # position (m), heading (deg), u v (m/s), r (rad/s)
    model:               # (3.12)-(3.13); defaults are Table 3.2 (MEDUSA)
      {m: 17, Iz: 1, X_udot: -20, Y_vdot: -30, N_rdot: -8.69, X_u: -0.2, Y_v: -50, N_r: -4.14, X_uu: -25, Y_vv: -0.01, N_rr: -6.23}
    thrusters: {enabled: false, arm: 0.15, max_forward: 21.6, max_reverse: 21.6}   # Sec. 3.5: tau_u = Fs + Fp, tau_r = arm (Fs - Fp); each force clipped to [-max_reverse, max_forward] N (limits inferred)
    controller:
      type: outer-inner   # outer-inner (4.11)+(4.22), full-information (4.8)+(4.22), heading-surge (6.2)-(6.5)+PID
      K: [[0.5, 0], [0, 0.5]]   # symmetric positive definite (1/s)
      n: 5   # saturation scale of tanh(e'/n) (m), > 0
      delta: -0.02   # controlled-point offset (m), < 0
      k_u: 10   # inner-loop surge gain (4.22)
      k_r: 10   # inner-loop yaw-rate gain (4.22)
  - name: "v3"
    role: relative-position   # leader (tracks the mission), relative-position (Sec. 5.1), ranges (Sec. 5.2)
    in_current: true   # does the current act on this vehicle
    follows: ["v1"]   # the mission leader
    relay: "v2"   # the GCV: whose USBL fixes / psi_M and bits reach it ("" = own, or leader 1)
    observer: {damping: 0.7, w1: 0.7, w2: 1.4}   # two pole pairs (rad/s), (5.20)/(5.43)
    strategy: strategy-3   # strategy-3 (5.11)/(5.14); strategy-1, strategy-2 for comparison
    offset: [20, 0]   # [dx, dy]: dx behind along the leader's path, dy to its right (m)
    avoid_discontinuities: recorded-path   # Sec. 5.1.2: off (jumps at segment changes, as flown), recorded-path (shoal's), thesis (threshold and cases)
    initial: {x: 2, y: -22, psi_deg: 90, u: 0.5, v: 0, r: 0}   # position (m), heading (deg), u v (m/s), r (rad/s)
    model:               # (3.12)-(3.13); defaults are Table 3.2 (MEDUSA)
      {m: 17, Iz: 1, X_udot: -20, Y_vdot: -30, N_rdot: -8.69, X_u: -0.2, Y_v: -50, N_r: -4.14, X_uu: -25, Y_vv: -0.01, N_rr: -6.23}
    thrusters: {enabled: false, arm: 0.15, max_forward: 21.6, max_reverse: 21.6}   # Sec. 3.5: tau_u = Fs + Fp, tau_r = arm (Fs - Fp); each force clipped to [-max_reverse, max_forward] N (limits inferred)
    controller:
      type: outer-inner   # outer-inner (4.11)+(4.22), full-information (4.8)+(4.22), heading-surge (6.2)-(6.5)+PID
      K: [[0.5, 0], [0, 0.5]]   # symmetric positive definite (1/s)
      n: 5   # saturation scale of tanh(e'/n) (m), > 0
      delta: -0.02   # controlled-point offset (m), < 0
      k_u: 10   # inner-loop surge gain (4.22)
      k_r: 10   # inner-loop yaw-rate gain (4.22)
  - name: "v4"
    role: ranges   # leader (tracks the mission), relative-position (Sec. 5.1), ranges (Sec. 5.2)
    in_current: true   # does the current act on this vehicle
    follows: ["v2", "v3"]   # [leader 1, leader 2]: xM points from leader 2 to leader 1
    relay: "v2"   # the GCV: whose USBL fixes / psi_M and bits reach it ("" = own, or leader 1)
    observer: {damping: 0.7, w1: 0.7, w2: 1.4}   # two pole pairs (rad/s), (5.20)/(5.43)
    target_M: [0, -2]   # Mpd, the target in {M} (m); yM is to the right of xM
    min_baseline: 0.5   # leaders closer than this are degenerate (m)
    initial: {x: 5, y: -17, psi_deg: 90, u: 0.5, v: 0, r: 0}   # position (m), heading (deg), u v (m/s), r (rad/s)
    model:               # (3.12)-(3.13); defaults are Table 3.2 (MEDUSA)
      {m: 17, Iz: 1, X_udot: -20, Y_vdot: -30, N_rdot: -8.69, X_u: -0.2, Y_v: -50, N_r: -4.14, X_uu: -25, Y_vv: -0.01, N_rr: -6.23}
    thrusters: {enabled: false, arm: 0.15, max_forward: 21.6, max_reverse: 21.6}   # Sec. 3.5: tau_u = Fs + Fp, tau_r = arm (Fs - Fp); each force clipped to [-max_reverse, max_forward] N (limits inferred)
    controller:
      type: outer-inner   # outer-inner (4.11)+(4.22), full-information (4.8)+(4.22), heading-surge (6.2)-(6.5)+PID
      K: [[0.5, 0], [0, 0.5]]   # symmetric positive definite (1/s)
      n: 5   # saturation scale of tanh(e'/n) (m), > 0
      delta: -0.02   # controlled-point offset (m), < 0
      k_u: 10   # inner-loop surge gain (4.22)
      k_r: 10   # inner-loop yaw-rate gain (4.22)
  - name: "v5"
    role: ranges   # leader (tracks the mission), relative-position (Sec. 5.1), ranges (Sec. 5.2)
    in_current: true   # does the current act on this vehicle
    follows: ["v2", "v3"]   # [leader 1, leader 2]: xM points from leader 2 to leader 1
    relay: "v2"   # the GCV: whose USBL fixes / psi_M and bits reach it ("" = own, or leader 1)
    observer: {damping: 0.7, w1: 0.7, w2: 1.4}   # two pole pairs (rad/s), (5.20)/(5.43)
    target_M: [0, 2]   # Mpd, the target in {M} (m); yM is to the right of xM
    min_baseline: 0.5   # leaders closer than this are degenerate (m)
    initial: {x: -5, y: -17, psi_deg: 90, u: 0.5, v: 0, r: 0}   # position (m), heading (deg), u v (m/s), r (rad/s)
    model:               # (3.12)-(3.13); defaults are Table 3.2 (MEDUSA)
      {m: 17, Iz: 1, X_udot: -20, Y_vdot: -30, N_rdot: -8.69, X_u: -0.2, Y_v: -50, N_r: -4.14, X_uu: -25, Y_vv: -0.01, N_rr: -6.23}
    thrusters: {enabled: false, arm: 0.15, max_forward: 21.6, max_reverse: 21.6}   # Sec. 3.5: tau_u = Fs + Fp, tau_r = arm (Fs - Fp); each force clipped to [-max_reverse, max_forward] N (limits inferred)
    controller:
      type: outer-inner   # outer-inner (4.11)+(4.22), full-information (4.8)+(4.22), heading-surge (6.2)-(6.5)+PID
      K: [[0.5, 0], [0, 0.5]]   # symmetric positive definite (1/s)
      n: 5   # saturation scale of tanh(e'/n) (m), > 0
      delta: -0.02   # controlled-point offset (m), < 0
      k_u: 10   # inner-loop surge gain (4.22)
      k_r: 10   # inner-loop yaw-rate gain (4.22)
