"""The light play client: a live session from the terminal, a Rerun web viewer, and a Python API.

`Session`, `SessionError` and `ServerGone` load on first use, so `import playclient.cli` (the `playroom` parser) stays
free of zenoh and numpy.
"""

import importlib

__all__ = ["ServerGone", "Session", "SessionError"]


def __getattr__(name: str):
    """Returns a public name of the package, importing `playclient.session` on first use."""
    if name not in __all__:
        raise AttributeError(f"module 'playclient' has no attribute {name!r}")
    value = getattr(importlib.import_module("playclient.session"), name)
    globals()[name] = value
    return value
