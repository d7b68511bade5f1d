"""Rig parameter sets: the sources' tables and the book's choices, each number once."""
