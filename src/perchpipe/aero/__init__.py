"""Aerodynamics: wing geometry, the extended Weissinger lifting line, airfoil polars, post-stall models, the aero database (Chapter 1, Chapter 2 aero)."""
