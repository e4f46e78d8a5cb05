# Rejected: a controller period of 1/3 s is not a multiple of dt = 0.01 s.
# expect: vehicles[0].controller.rate = 3: its period must be a whole multiple of dt = 0.01 s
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
      rate: 3  # <- error
      K: [[0.5, 0], [0, 0.5]]
      n: 5
      delta: -0.02
