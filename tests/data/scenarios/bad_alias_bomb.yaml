# Rejected: nested aliases (a 'billion laughs' file) under unknown keys; the aliases
# are not expanded.
# expect: bomb = [x, x, x, x, x, x, x, x, x, x]: unknown key
name: corpus
bomb: &a [x, x, x, x, x, x, x, x, x, x]  # <- error
bomb2: &b [*a, *a, *a, *a, *a, *a, *a, *a, *a, *a]
bomb3: &c [*b, *b, *b, *b, *b, *b, *b, *b, *b, *b]
bomb4: [*c, *c, *c, *c, *c, *c, *c, *c, *c, *c]
duration: 5
mission:
  start: [0, 0]
  course_deg: 90
  speed: 0.5
  segments:
    - line: 40
vehicles:
  - name: lead
