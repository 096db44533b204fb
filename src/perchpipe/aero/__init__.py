"""Aerodynamics: wing geometry, the extended Weissinger lifting line, airfoil polars, post-stall models
and the aero database (Chapter 1, and the aerodynamics of Chapter 2).
"""
