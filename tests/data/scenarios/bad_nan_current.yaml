# Rejected: a current of .NaN.
# expect: current[0] = nan: must be finite
name: corpus
duration: 5
current: [.NaN, 0]  # <- error
mission:
  start: [0, 0]
  course_deg: 90
  speed: 0.5
  segments:
    - line: 40
vehicles:
  - name: lead
