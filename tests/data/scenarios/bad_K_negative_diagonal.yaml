# Rejected: K = diag(0.5, -0.5) is not positive definite.
# expect: vehicles[0].controller.K = [[0.5, 0], [0, -0.5]]: must be positive definite
name: corpus
duration: 5
mission:
  start: [0, 0]
  course_deg: 90
  speed: 0.5
  segments:
    - line: 40
vehicles:
  - name: lead
    controller:
      K: [0.5, -0.5]  # <- error
