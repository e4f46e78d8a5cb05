# Rejected: a relayed current fused with no noise of its own.
# expect: realism.filters.relay_current_sigma = 0: must be finite and > 0
name: corpus
dt: 0.02
duration: 20
output_rate: 5
realism:
  enabled: true
  filters: {relay_current: true, relay_current_sigma: 0}  # <- error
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
