# Rejected: a ranges follower whose second leader does not exist.
# expect: vehicles[2].follows = "ghost": no vehicle has this name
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
    follows: [a, ghost]  # <- error
