# Rejected: a relay that is not a vehicle.
# expect: vehicles[1].relay = "ghost": no vehicle has this name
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
  - name: f
    role: relative-position
    follows: lead
    relay: ghost  # <- error
