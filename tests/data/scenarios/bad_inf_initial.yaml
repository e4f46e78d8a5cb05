# Rejected: a YAML .inf for an initial position.
# expect: vehicles[0].initial.x = inf: must be finite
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
    initial: {x: .inf, y: -10, psi_deg: 90}  # <- error
    controller:
      type: outer-inner
      K: [[0.5, 0], [0, 0.5]]
      n: 5
      delta: -0.02
