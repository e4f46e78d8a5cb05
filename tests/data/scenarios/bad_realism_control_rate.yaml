# Rejected: a control period that is not a whole number of steps.
# expect: realism.control_rate = 3: its period must be a whole multiple of dt
name: corpus
dt: 0.02
duration: 20
output_rate: 5
realism:
  enabled: true
  control_rate: 3  # <- error
mission:
  start: [0, 0]
  course_deg: 270
  speed: 0.3
  segments:
    - line: 75
    - arc: {radius: 20, angle_deg: 180}
vehicles:
  - name: SSV
    initial: {x: 0, y: 0, psi_deg: 270, u: 0.3}
    controller: {type: heading-surge}
  - name: GCV
    role: relative-position
    follows: SSV
    offset: [17, 5]
    initial: {x: 3, y: 19, psi_deg: 270, u: 0.3}
    controller: {type: heading-surge}
