# Rejected: two ranges followers that follow each other.
# expect: vehicles = a cycle c1 -> c2 -> c1: leader-follower graphs must be acyclic
name: corpus
duration: 5
mission:
  start: [0, 0]
  course_deg: 90
  speed: 0.5
  segments:
    - line: 40
vehicles:  # <- error
  - name: lead
  - name: a
    role: relative-position
    follows: lead
  - name: c1
    role: ranges
    follows: [c2, a]
  - name: c2
    role: ranges
    follows: [c1, a]
