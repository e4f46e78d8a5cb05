# Rejected: a key indented under a scalar.
# expect: not valid YAML: illegal map value
name: corpus
dt: 0.01
duration: 5
  output_rate: 10  # <- error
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
      delta: -0.02
