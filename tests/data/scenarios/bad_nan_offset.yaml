# Rejected: a follower offset with .nan.
# expect: vehicles[1].offset[0] = nan: must be finite and > 0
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
  - name: f
    role: relative-position
    follows: lead
    offset: [.nan, 0]  # <- error
