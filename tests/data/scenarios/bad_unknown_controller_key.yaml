# Rejected: a key of another controller: hold_enter belongs to heading-surge only.
# expect: vehicles[0].controller.hold_enter = "0.1": unknown key; allowed here:
# expect-allowed: K, delta, disturbance, inner_rate, k_r, k_u, n, rate, type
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
    controller:
      type: outer-inner
      K: [[0.5, 0], [0, 0.5]]
      n: 5
      hold_enter: 0.1  # <- error
      delta: -0.02
