# Rejected: a file cut off inside a flow sequence.
# expect: not valid YAML: end of sequence flow not found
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
    initial: {x: 0, y: 0}
current: [0.5,
  # <- error