# Rejected: strategy 3 with dx = 0 (the target would sit on the leader).
# expect: vehicles[1].offset[0] = 0: must be finite and > 0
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
    offset: [0, 5]  # <- error
