"""Generators of synthetic, labelled data sets (tensile sessions, TTC runs, ...)."""
