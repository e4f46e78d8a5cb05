# Rejected: dt = .nan.
# expect: dt = nan: must be finite and > 0
name: corpus
duration: 5
dt: .nan  # <- error
mission:
  start: [0, 0]
  course_deg: 90
  speed: 0.5
  segments:
    - line: 40
vehicles:
  - name: lead
