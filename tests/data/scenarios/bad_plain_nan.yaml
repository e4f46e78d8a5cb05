# Rejected: 'nan' without YAML's dot is not a number.
# expect: mission.speed = nan: must be finite and > 0
name: corpus
duration: 5
mission:
  start: [0, 0]
  course_deg: 90
  speed: nan  # <- error
  segments:
    - line: 40
vehicles:
  - name: lead
