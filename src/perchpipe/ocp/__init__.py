"""Optimal control: perching problems, their transcription (direct collocation, direct shooting) and solvers (Chapter 3)."""
