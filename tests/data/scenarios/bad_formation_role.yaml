# Rejected: no such role.
# expect: vehicles[1].role = "wingman": must be one of leader, relative-position, ranges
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
    role: wingman  # <- error
