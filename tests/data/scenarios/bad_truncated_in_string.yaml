# Rejected: a file cut off inside a quoted string.
# expect: vehicles[0].name = "lea
name: corpus
duration: 5
mission:
  start: [0, 0]
  course_deg: 90
  speed: 0.5
  segments:
    - line: 40
vehicles:
  - name: "lea  # <- error
