# Rejected: a positive (energy-injecting) drag coefficient.
# expect: vehicles[0].model.N_r = 4.14: must be <= 0 (drag must dissipate energy)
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
    model:
      N_r: 4.14  # <- error
    controller:
      type: outer-inner
      K: [[0.5, 0], [0, 0.5]]
      n: 5
      delta: -0.02
