# Rejected: offset belongs to relative-position followers.
# expect: vehicles[2].offset = [1, 2]: unknown key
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
    follows: [a, lead]
    offset: [1, 2]  # <- error
