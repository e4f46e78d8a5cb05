# Rejected: zero yaw inertia.
# expect: vehicles[0].model.Iz = 0: must be finite and > 0
name: corpus
duration: 5
mission:
  start: [0, 0]
  course_deg: 90
  speed: 0.5
  segments:
    - line: 40
vehicles:
  - name: lead
    model:
      Iz: 0  # <- error
