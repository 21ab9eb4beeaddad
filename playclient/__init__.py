"""The light play client: a live session from the terminal, a Rerun web viewer, and a Python API."""

from playclient.session import Session, SessionError

__all__ = ["Session", "SessionError"]
