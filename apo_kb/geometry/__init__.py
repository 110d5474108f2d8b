"""Geometry: relations and their classifier, poses, vectors, surfaces and shapes.

Imports nothing of apo_kb but ``errors`` and ``tolerances``.
"""
