# Rejected: an empty mission mapping (no segments).
# expect: mission.segments = (missing): a mission needs a list of segments
name: corpus
duration: 5
mission: {}  # <- error
vehicles:
  - name: lead
