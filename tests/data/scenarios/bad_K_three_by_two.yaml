# Rejected: a gain matrix of the wrong shape.
# expect: vehicles[0].controller.K = [[1, 0], [0, 1], [0, 0]]: must be a number k (K = k I), a diagonal [k_x, k_y], or a matrix [[a, b], [c, d]]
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
      K: [[1, 0], [0, 1], [0, 0]]  # <- error
      n: 5
      delta: -0.02
