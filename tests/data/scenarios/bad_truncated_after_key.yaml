# Rejected: a file cut off right after 'vehicles:'.
# expect: vehicles = (empty): must be a list
name: corpus
duration: 5
mission:
  start: [0, 0]
  course_deg: 90
  speed: 0.5
  segments:
    - line: 40
vehicles:  # <- error
