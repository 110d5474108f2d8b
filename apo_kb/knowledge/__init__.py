"""Knowledge: the YAML's objects, schemas, cross-checks, formulas and the procedure tree.

Pure: documents come parsed; reading files is :mod:`apo_kb.files`.
"""
