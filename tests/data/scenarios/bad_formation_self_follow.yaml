# Rejected: a follower that follows itself (a cycle of one).
# expect: vehicles[1].follows = "f": a vehicle cannot follow itself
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
    follows: f  # <- error
