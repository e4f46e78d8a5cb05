# Rejected: an unknown key inside an arc.
# expect: mission.segments[1].angle = "180": unknown key; allowed here:
# expect-allowed: angle_deg, radius
name: corpus
dt: 0.01
duration: 5
mission:
  start: [0, 0]
  course_deg: 90
  speed: 0.5
  segments:
    - line: 40
    - arc: {radius: 10, angle: 180}  # <- error
vehicles:
  - name: alpha
    initial: {x: 0, y: -10, psi_deg: 90}
    controller:
      type: outer-inner
      K: [[0.5, 0], [0, 0.5]]
      n: 5
      delta: -0.02
