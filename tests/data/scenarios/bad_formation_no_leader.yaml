# Rejected: two followers following each other, no leader at all.
# expect: vehicles[0].follows = "b": a relative-position follower follows a mission leader
name: corpus
duration: 5
mission:
  start: [0, 0]
  course_deg: 90
  speed: 0.5
  segments:
    - line: 40
vehicles:
  - name: a
    role: relative-position
    follows: b  # <- error
  - name: b
    role: relative-position
    follows: a
