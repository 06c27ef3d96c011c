"""Leaf package of what every layer shares; imports nothing else of the project."""
