# Accepted: a heading-surge vehicle with a PID inner loop and a current; rate defaults to 5 Hz.
name: hs-corpus
dt: 0.02
duration: 12.5
output_rate: 5
current: [0.1, -0.05]
mission:
  start: [2, 3]
  course_deg: -45
  speed: 0.4
  segments:
    - arc: {radius: 8, angle_deg: -90}
    - line: 15
vehicles:
  - name: hs
    controller:
      type: heading-surge
      disturbance: target-velocity
      K: [0.4, 0.6]
      n: 3
      hold_enter: 0.01
      hold_exit: 0.03
      max_heading_rate: 0.8
      pid: {kp_psi: 9, ki_psi: 0.5, kd_psi: 4, kp_u: 15, ki_u: 1, integral_limit: 3}
  - name: oi
    initial: {x: -5, y: 0, psi_deg: 45, u: 0.2, v: 0, r: 0.01}
    model: {m: 20, X_u: -0.3}
    controller:
      type: full-information
      disturbance: zero
      rate: 10
      K: 0.7
      n: 4
      delta: -0.05
      k_u: 12
      k_r: 8
