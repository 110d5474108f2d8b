"""Pictures and reports: the Gaussian sphere of a contact set, the procedure tree
with a step's path, scenes with their contacts, and one HTML page per run.

matplotlib is imported inside the functions: a command-line query must not pay
for it.
"""
