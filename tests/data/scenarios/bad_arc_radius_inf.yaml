# Rejected: an arc radius written as .inf.
# expect: mission.segments[0].radius = inf: must be finite and > 0
name: corpus
duration: 5
mission:
  start: [0, 0]
  course_deg: 90
  speed: 0.5
  segments:
    - arc: {radius: .inf, angle_deg: 90}  # <- error
vehicles:
  - name: lead
