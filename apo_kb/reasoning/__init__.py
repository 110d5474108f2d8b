"""Reasoning: facts and the rule engine, conditions, observables, the disassembly
test, the clean-up, slot instantiation and the recognition of a step."""
