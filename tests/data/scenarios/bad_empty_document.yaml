# Rejected: an empty document (only comments); no line to name.
# expect: mission = (missing): a scenario needs a mission
# expect-no-line
