"""Workflow stages: the only code that reads and writes artifacts and knows results/ paths."""
