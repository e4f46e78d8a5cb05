# Rejected: a ranges target with -.inf.
# expect: vehicles[2].target_M[1] = -inf: must be finite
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
    target_M: [0, -.inf]  # <- error
