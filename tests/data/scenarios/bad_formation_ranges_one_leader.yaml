# Rejected: ranges need two leaders.
# expect: vehicles[2].follows = [a]: a ranges follower follows exactly two vehicles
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
    follows: [a]  # <- error
