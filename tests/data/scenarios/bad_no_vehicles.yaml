# Rejected: an empty list of vehicles.
# expect: vehicles = []: a scenario needs at least one vehicle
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
vehicles: []  # <- error
