# Rejected: a title with the Latin-1 byte 0xe9 (summary.json must be UTF-8).
# expect: title = "caf\xe9": must be UTF-8 text
name: corpus
title: café  # <- error
duration: 5
mission:
  start: [0, 0]
  course_deg: 90
  speed: 0.5
  segments:
    - line: 40
vehicles:
  - name: lead
