# Rejected: a tab used for indentation.
# expect: not valid YAML
name: corpus
duration: 5
mission:
  start: [0, 0]
  course_deg: 90
  speed: 0.5
  segments:
    - line: 40
vehicles:
	- name: lead  # <- error
