# Accepted: a leader, a relative-position follower (defaults: strategy 3, dx = 10) and a
# ranges follower.
name: corpus
duration: 5
mission:
  start: [0, 0]
  course_deg: 90
  speed: 0.5
  segments:
    - line: 40
current: [0.5, 0]
vehicles:
  - name: lead
    in_current: false
  - name: a
    role: relative-position
    follows: lead
  - name: b
    role: relative-position
    follows: lead
    offset: [20, 0]
    relay: a
  - name: c
    role: ranges
    follows: [a, b]
    target_M: [0, 2]
