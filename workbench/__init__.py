"""Tire characterisation and validation workbench.

From specimen tests (rubber, cord-rubber coupons, DIC) to a finite-element tire model that is
validated, never calibrated, against full-tire tests. SI units and SAE J670 axes inside.
"""

__version__ = "0.1.0"
