# Rejected: an inner-loop gain k_u = 0.
# expect: vehicles[0].controller.k_u = 0: must be finite and > 0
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
      k_u: 0  # <- error
