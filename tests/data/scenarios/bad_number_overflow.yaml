# Rejected: 1e400 overflows a double.
# expect: duration = "1e400": must be a number
name: corpus
duration: 1e400  # <- error
mission:
  start: [0, 0]
  course_deg: 90
  speed: 0.5
  segments:
    - line: 40
vehicles:
  - name: lead
