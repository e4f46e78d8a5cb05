# Rejected: delta belongs to the outer loop, not to heading-surge.
# expect: vehicles[0].controller.delta = "-0.02": unknown key; allowed here:
# expect-allowed: K, disturbance, hold_enter, hold_exit, max_heading_rate, n, pid, rate, type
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
      type: heading-surge
      rate: 5
      K: [[0.5, 0], [0, 0.5]]
      n: 5
      delta: -0.02  # <- error
