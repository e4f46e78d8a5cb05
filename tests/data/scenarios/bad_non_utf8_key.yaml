# Rejected: a key with a Latin-1 byte 0xe9 (not UTF-8).
# expect: unknown key; allowed here: controller, in_current, initial, model, name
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
    réle: leader  # <- error
