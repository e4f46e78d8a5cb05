# Rejected: K = 0 is not positive definite.
# expect: vehicles[0].controller.K = [[0, 0], [0, 0]]: must be positive definite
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
      K: 0  # <- error
