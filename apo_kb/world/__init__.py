"""World models: scenes as objects with poses and two-level surfaces, and their contacts."""
