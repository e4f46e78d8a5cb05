# Rejected: a negative min_baseline.
# expect: vehicles[2].min_baseline = -1: must be finite and > 0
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
  - name: c
    role: ranges
    follows: [lead, a]
    min_baseline: -1  # <- error
