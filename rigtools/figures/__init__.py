"""Figures: the house style (:mod:`.style`) and every plot function of the book, by subject."""
