"""`SessionAccess`: who may drive one live session (its secret key, its invite code, its players).

Any Zenoh peer that reaches a server can find its sessions (their liveliness tokens) and send requests on
them; only the players may act. The opener gets the session key and the invite code in `OpenSession`'s
reply, a second person who has the invite gets the key in `JoinSession`'s reply, and every other session
request must carry the key. Refusals name what is missing and change nothing; keys and invites are compared
in constant time and never appear in errors or logs. What this does not stop (a peer that reads the
requests in flight, on a network without TLS, or declares queryables on our keys) is for Zenoh's TLS and
access control (docs/networking.md, "Who may drive a session").
"""

from __future__ import annotations

import hmac
import secrets
from dataclasses import dataclass, field

from recordings import live

KEY_BYTES = 16
"""Random bytes in a session key (hex: 32 characters)."""
INVITE_BYTES = 8
"""Random bytes in an invite code (hex: 16 characters, short enough to read out or paste)."""


@dataclass(eq=False)
class SessionAccess:
    """One session's secrets and the client ids of the players who hold them."""

    key: str = field(default_factory=lambda: secrets.token_hex(KEY_BYTES))
    """The secret every request on the session carries after `OpenSession` or `JoinSession`."""
    invite: str = field(default_factory=lambda: secrets.token_hex(INVITE_BYTES))
    """The code a second person joins with (`JoinSession.invite`); the owner's client shows it."""
    players: set[str] = field(default_factory=set)
    """Client ids that opened or joined the session (only their liveliness tokens keep it alive)."""

    def check(self, message: live.LiveMessage) -> None:
        """Raises PermissionError naming the field unless `message` may act on this session.

        `JoinSession` needs the invite code; every other session request needs the session key.
        """
        name, session_id = type(message).__name__, getattr(message, "session_id", "")
        if isinstance(message, live.JoinSession):
            if not message.invite:
                raise PermissionError(
                    f"JoinSession.invite: missing; joining session {session_id} needs the invite code its "
                    "owner's client shows (/invite in `playroom play`; `playroom play --join ID --invite CODE`)"
                )
            if not _same(message.invite, self.invite):
                raise PermissionError(
                    f"JoinSession.invite: not the invite code of session {session_id}; ask its owner for "
                    "the code /invite shows"
                )
            return
        given = getattr(message, "session_key", None)
        if given is None:
            raise PermissionError(f"{name}: not a request on a session")
        if not given:
            raise PermissionError(
                f"{name}.session_key: missing; requests on session {session_id} must carry the session key "
                "that its OpenSession or JoinSession reply gave (playclient.Session adds it); join with "
                "the owner's invite code to get one"
            )
        if not _same(given, self.key):
            raise PermissionError(
                f"{name}.session_key: not the key of session {session_id}; only its players may act on it "
                "(join with the owner's invite code)"
            )


def _same(given: str, expected: str) -> bool:
    """Returns whether two secrets are equal, in time that does not depend on where they differ."""
    return hmac.compare_digest(given.encode("utf-8"), expected.encode("utf-8"))
