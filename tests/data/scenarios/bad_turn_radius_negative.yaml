# Rejected: a negative turn radius.
# expect: mission.segments[1].radius = -10: a turn radius must be > 0; turn left with a negative angle
name: corpus
dt: 0.01
duration: 5
mission:
  start: [0, 0]
  course_deg: 90
  speed: 0.5
  segments:
    - line: 40
    - arc: {radius: -10, angle_deg: 180}  # <- error
vehicles:
  - name: alpha
    initial: {x: 0, y: -10, psi_deg: 90}
    controller:
      type: outer-inner
      K: [[0.5, 0], [0, 0.5]]
      n: 5
      delta: -0.02
