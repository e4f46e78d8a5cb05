# Rejected: an empty vehicle name.
# expect: vehicles[0].name = "": must be non-empty
name: corpus
duration: 5
mission:
  start: [0, 0]
  course_deg: 90
  speed: 0.5
  segments:
    - line: 40
vehicles:
  - name: ""  # <- error
