# Rejected: 3 Hz rows with dt = 0.01 would be every 33.3 steps.
# expect: output_rate = 3: its period must be a whole multiple of dt = 0.01 s
name: corpus
duration: 5
mission:
  start: [0, 0]
  course_deg: 90
  speed: 0.5
  segments:
    - line: 40
output_rate: 3  # <- error
vehicles:
  - name: alpha
