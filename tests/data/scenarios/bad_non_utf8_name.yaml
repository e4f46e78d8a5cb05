# Rejected: a vehicle name with the bytes 0xff 0xfe (not UTF-8).
# expect: vehicles[0].name = "lead\xff\xfe": must be UTF-8 text without control characters
name: corpus
duration: 5
mission:
  start: [0, 0]
  course_deg: 90
  speed: 0.5
  segments:
    - line: 40
vehicles:
  - name: leadÿþ  # <- error
