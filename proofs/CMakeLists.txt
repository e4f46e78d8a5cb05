# proofs/: the thesis's propositions as certificates (issue 5). Nothing is built here yet.
