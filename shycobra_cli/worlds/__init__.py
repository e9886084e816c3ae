"""Worlds: the geometry behind constraint functions and generators, one package each.

``planar`` is pure numpy (the teaching and test world).
"""
