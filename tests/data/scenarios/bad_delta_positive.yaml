# Rejected: delta > 0 (must be < 0).
# expect: vehicles[0].controller.delta = 0.02: must be finite and < 0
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
      delta: 0.02  # <- error
