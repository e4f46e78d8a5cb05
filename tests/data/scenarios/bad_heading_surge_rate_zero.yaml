# Rejected: the discrete heading-surge law at rate 0.
# expect: vehicles[0].controller.rate = 0: the heading-surge controller is discrete: give a rate > 0 Hz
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
vehicles:
  - name: alpha
    initial: {x: 0, y: -10, psi_deg: 90}
    controller:
      type: heading-surge
      rate: 0  # <- error
      K: [[0.5, 0], [0, 0.5]]
      n: 5
