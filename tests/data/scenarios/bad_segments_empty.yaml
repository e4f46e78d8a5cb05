# Rejected: an empty list of segments.
# expect: mission.segments = []: a mission needs at least one segment
name: corpus
dt: 0.01
duration: 5
mission:
  start: [0, 0]
  course_deg: 90
  speed: 0.5
  segments: []  # <- error
vehicles:
  - name: alpha
    initial: {x: 0, y: -10, psi_deg: 90}
    controller:
      type: outer-inner
      K: [[0.5, 0], [0, 0.5]]
      n: 5
      delta: -0.02
