# Rejected: a document that is one word.
# expect: (document) = "corpus": must be a mapping of keys to values
# expect-no-line
corpus
