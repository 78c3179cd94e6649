"""Quiet access to SfePy: the one place that imports it.

Importing ``sfepy.terms`` prints a warning about jax to stdout (which would break ``--json``) and
SfePy logs every step through its ``output`` function. :func:`sfepy` imports it once with stdout
redirected to stderr-nowhere, turns its output off and registers the workbench's own terms.
"""

from __future__ import annotations

import contextlib
import functools
import io

from . import terms


@functools.lru_cache(maxsize=1)
def sfepy():
    """Import SfePy silently, switch its log off, register our terms; return the module."""
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
        import sfepy as _sfepy  # heavy (SfePy, seconds): only for the reference engine
        import sfepy.discrete  # noqa: F401
        import sfepy.discrete.fem  # noqa: F401
        import sfepy.terms  # noqa: F401  (prints the jax warning)
        from sfepy.base.base import output
    output.set_output(quiet=True)

    terms.register()
    return _sfepy


def sfepy_mesh_class():
    sfepy()
    from sfepy.discrete.fem import Mesh  # heavy (SfePy, seconds): only for the reference engine

    return Mesh
