# Rejected: an unknown model coefficient.
# expect: vehicles[0].model.X_vv = "-1": unknown key; allowed here:
# expect-allowed: Iz, N_r, N_rdot, N_rr, X_u, X_udot, X_uu, Y_v, Y_vdot, Y_vv, m
name: corpus
dt: 0.01
duration: 5
mission:
  start: [0, 0]
  course_deg: 90
  speed: 0.5
  segments:
    - line: 40
    - arc: {radius: 10, angle_deg: 180}
vehicles:
  - name: alpha
    initial: {x: 0, y: -10, psi_deg: 90}
    model: {m: 17,
            X_vv: -1}  # <- error
    controller:
      type: outer-inner
      K: [[0.5, 0], [0, 0.5]]
      n: 5
      delta: -0.02
