# Rejected: a vehicle name with '/', which would break the CSV columns.
# expect: vehicles[0].name = "a/b": must be non-empty, without spaces
name: corpus
duration: 5
mission:
  start: [0, 0]
  course_deg: 90
  speed: 0.5
  segments:
    - line: 40
vehicles:
  - name: a/b  # <- error
