# Rejected: an arc with a negative radius.
# expect: mission.segments[1].radius = -10: a turn radius must be > 0
name: corpus
duration: 5
mission:
  start: [0, 0]
  course_deg: 90
  speed: 0.5
  segments:
    - line: 40
    - arc: {radius: -10, angle_deg: 90}  # <- error
vehicles:
  - name: lead
