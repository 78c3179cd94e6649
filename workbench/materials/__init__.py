"""Hyperelastic and viscoelastic rubber models, homogeneous-mode stresses, fits, stability.

Pure constitutive functions and fits; nothing here knows about finite elements.
"""

from .hyperelastic import MODELS, MODES, Model, get_model, mode_stretches

__all__ = ["MODELS", "MODES", "Model", "get_model", "mode_stretches"]
