# Rejected: a document that is a list, not a mapping.
# expect: (document) = - name: corpus
# expect-no-line
- name: corpus
- duration: 5
