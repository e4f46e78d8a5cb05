# Rejected: a mission key with nothing under it.
# expect: mission = (empty): must be a mapping of keys to values
name: corpus
duration: 5
mission:  # <- error
vehicles:
  - name: lead
