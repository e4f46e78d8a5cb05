# Rejected: followers step at dt and take d_hat from their observer.
# expect: vehicles[1].controller.rate = "5": unknown key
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
  - name: a
    role: relative-position
    follows: lead
    controller:
      rate: 5  # <- error
