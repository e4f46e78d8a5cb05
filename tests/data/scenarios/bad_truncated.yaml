# Rejected: a file cut off inside a flow mapping.
# expect: not valid YAML: end of map flow not found
name: corpus
dt: 0.01
duration: 5
mission:
  start: [0, 0]
  course_deg: 90
  speed: 0.5
  segments:
    - line: 40
    - arc: {radius: 10,
            angle_d  # <- error