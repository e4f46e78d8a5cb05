# Rejected: vehicles given as a mapping.
# expect: vehicles = {name: alpha}: must be a list
name: corpus
dt: 0.01
duration: 5
mission:
  start: [0, 0]
  course_deg: 90
  speed: 0.5
  segments:
    - line: 40
    - arc: {radius: 10, angle_deg: 180}
vehicles: {name: alpha}  # <- error
