# Rejected: observer damping 0 puts the poles on the imaginary axis.
# expect: vehicles[1].observer.damping = 0: must be finite and > 0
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
    observer: {damping: 0, w1: 0.7, w2: 1.4}  # <- error
