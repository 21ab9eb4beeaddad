"""`AgentServer`: one Zenoh session that hosts live sessions, answers their requests and announces itself.

Keys (`recordings.live`): the server's token `KEY_SERVER_ALIVE` and queryable `KEY_SERVER_CONTROL`
(`OpenSession`, `ServerInfoRequest`); one queryable `playroom/<server>-$*/control` for all of its sessions'
requests (so an unknown id of ours gets an error reply); each session's token `KEY_SESSION_ALIVE`. Clients
hold `KEY_CLIENT_ALIVE` tokens: when a session's last one goes, it lives `grace_s` more, then is saved.

Every request gets a `Reply`, an error one (`query.reply_err`) when it is malformed, too big, of the wrong
version, for an unknown session or refused; the error is logged and nothing else is touched. Session
requests are refused unless they carry the session's key (`JoinSession`: its invite code), see
`agent_server.access`.
"""

from __future__ import annotations

import json
import logging
import secrets
import threading
import time
from pathlib import Path

import zenoh

from agent_server.config import ServerConfig, is_loopback
from agent_server.live_session import LiveSession
from agent_server.stepper import Stepper
from recordings import live, protocol
from recordings.writer import SessionWriter
from sim.actions import AvatarAction
from sim.language import heard_as

log = logging.getLogger("agent_server")


def zenoh_config(mode: str, listen: str = "", connect: str = "", config_file: str = "") -> zenoh.Config:
    """Returns a Zenoh config: `config_file`'s settings (TLS, user/password; docs/networking.md) with the
    given mode and endpoints, multicast scouting off (peers meet only as told)."""
    try:
        config = zenoh.Config.from_file(config_file) if config_file else zenoh.Config()
    except zenoh.ZError as exc:
        raise ValueError(f"--zenoh-config {config_file}: not a valid Zenoh config ({exc})") from None
    config.insert_json5("mode", json.dumps(mode))
    config.insert_json5("listen/endpoints", json.dumps([listen] if listen else []))
    config.insert_json5("connect/endpoints", json.dumps([connect] if connect else []))
    config.insert_json5("scouting/multicast/enabled", "false")
    return config


class AgentServer:
    """Hosts live sessions over Zenoh; `start()`, then `serve_forever()` or `stop()`."""

    def __init__(self, config: ServerConfig) -> None:
        self.config = config
        self.server_id = config.server_id or secrets.token_hex(3)
        self.sessions: dict[str, LiveSession] = {}
        self.errors = 0
        self._count = 0
        self._opening = 0
        self.last_closed: LiveSession | None = None
        """The session closed last (benchmarks read its tick times)."""
        self._lock = threading.Lock()
        self._finishing: set[LiveSession] = set()
        """Closed sessions whose recorders are still writing; `stop` waits for them."""
        self._stop = threading.Event()
        self._z = None
        self._keep: list = []
        self.stepper = Stepper(config.control_hz)

    # ------------------------------------------------------------------------------- lifecycle
    def start(self) -> AgentServer:
        """Opens the Zenoh session and declares the server's queryables and tokens."""
        cfg = self.config
        for role, policy in (("solver", cfg.policy), ("setter", cfg.setter_policy)):
            if policy not in ("scripted", "random", "idle"):
                # Import torch and read the weights now, not on the stepper thread when a session opens.
                from training.policies import load_policy

                load_policy(policy, role=role)
        if cfg.reward_model:
            from training.policies import load_reward_trace

            load_reward_trace(cfg.reward_model)  # fails here, with the directory named, if it does not load
        self._z = zenoh.open(
            zenoh_config("peer", listen=cfg.listen, connect=cfg.connect, config_file=cfg.zenoh_config)
        )
        z, sid = self._z, self.server_id
        self.stepper.start()
        self._keep = [
            z.declare_queryable(live.KEY_SERVER_CONTROL.format(server=sid), self._on_server_query),
            z.declare_queryable(f"playroom/{sid}-$*/control", self._on_session_query),
            z.liveliness().declare_subscriber("playroom/live/client/**", self._on_client, history=True),
            z.liveliness().declare_token(live.KEY_SERVER_ALIVE.format(server=sid)),
        ]
        via = f", connected to {cfg.connect}" if cfg.connect else ""
        log.info("agent server %s listening on %s%s (policy %s)", sid, cfg.listen, via, cfg.policy)
        if not is_loopback(cfg.listen) and not cfg.zenoh_config:
            log.warning(
                "listening off loopback without --zenoh-config: no TLS, no user/password; anyone may connect"
            )
        return self

    def serve_forever(self) -> None:
        """Runs the watchdog (orphaned sessions, dead loops) until `stop()` or Ctrl-C."""
        try:
            while not self._stop.wait(0.25):
                self.reap()
        except KeyboardInterrupt:
            pass
        finally:
            self.stop()

    def request_stop(self) -> None:
        """Asks `serve_forever` to return (safe from a signal handler)."""
        self._stop.set()

    def reap(self) -> None:
        """Saves and closes sessions whose clients left more than `grace_s` ago."""
        now = time.monotonic()
        for session_id, session in list(self.sessions.items()):
            gone = session.orphaned_since is not None and now - session.orphaned_since > self.config.grace_s
            if gone:
                log.info(
                    "session %s: no client for %.0f s; saving and closing", session_id, self.config.grace_s
                )
                self._close_session(session_id)

    def stop(self) -> None:
        """Saves every open episode, closes the sessions and the Zenoh session."""
        self._stop.set()
        for session_id in list(self.sessions):
            self._close_session(session_id)
        for session in list(self._finishing):  # closed by a request a moment ago: let it finish writing
            session.finished.wait(120.0)
        self.stepper.stop()
        for entity in self._keep:
            try:
                entity.undeclare()
            except Exception:  # already gone with the session
                pass
        self._keep = []
        if self._z is not None:
            self._z.close()
            self._z = None

    def __enter__(self) -> AgentServer:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()

    # ------------------------------------------------------------------------------- sessions
    def _publish(self, key: str, payload: bytes) -> None:
        z = self._z
        if z is not None:
            z.put(key, payload, express=True)

    def open_session(self, request: live.OpenSession) -> LiveSession:
        """Creates, starts and announces a session; raises ValueError when the server is full."""
        with self._lock:
            if len(self.sessions) + self._opening >= self.config.max_sessions:
                raise ValueError(
                    f"OpenSession: server full ({self.config.max_sessions} sessions); "
                    "try later or start the server with a larger --max-sessions"
                )
            self._count += 1
            self._opening += 1
            index = self._count
        session_id = f"{self.server_id}-{index:03d}"

        # What needs no GL happens here, off the stepper thread, so other sessions keep time: the recorder's
        # encoder process starts, and the first room is sampled.
        session = None
        try:
            record = self.config.record_dir
            writer = SessionWriter(Path(record) / session_id, session_id) if record else None
            session = LiveSession(session_id, self.config, self._publish, index, writer)
            session.access.players.add(request.client_id)
            room = session.room_for(request.seed)

            def create() -> None:
                try:
                    session.start(room, live.normalise_text(request.prompt), request.human_role)
                except Exception:
                    session.close()
                    raise
                self.stepper.sessions[session_id] = session

            self.stepper.call(create)
            with self._lock:
                self.sessions[session_id] = session
        except BaseException:
            if session is not None and session_id not in self.stepper.sessions:
                session.finish()
            raise
        finally:
            with self._lock:
                self._opening -= 1
        session.token = self._z.liveliness().declare_token(live.KEY_SESSION_ALIVE.format(session=session_id))
        return session

    def _close_session(self, session_id: str) -> None:
        with self._lock:
            session = self.sessions.pop(session_id, None)
            if session is None:
                return
            self._finishing.add(session)
        self.last_closed = session
        try:
            self.stepper.call(lambda: (self.stepper.sessions.pop(session_id, None), session.close()))
        except Exception:
            log.exception("session %s: closing failed", session_id)
        finally:
            session.finish()  # the recording's last writes, off the stepper thread
            self._finishing.discard(session)
        token = getattr(session, "token", None)
        if token is not None:
            try:
                token.undeclare()
            except Exception:
                pass
        if self.config.record_dir:
            log.info("session %s saved in %s", session_id, Path(self.config.record_dir) / session_id)

    def _on_client(self, sample: zenoh.Sample) -> None:
        parts = str(sample.key_expr).split("/")
        if len(parts) != 5:
            return
        session = self.sessions.get(parts[3])
        if session is None:
            return
        if parts[4] not in session.access.players:
            return  # a stranger's token neither keeps someone else's session alive nor restarts its grace
        if sample.kind == zenoh.SampleKind.PUT:
            session.clients.add(parts[4])
            session.orphaned_since = None
        else:
            session.clients.discard(parts[4])
            if not session.clients:
                session.orphaned_since = time.monotonic()
                log.info("session %s: last client left; %.0f s grace", parts[3], self.config.grace_s)

    # ------------------------------------------------------------------------------- requests
    def _reply(self, query: zenoh.Query, reply: live.Reply | live.ServerInfo) -> None:
        payload = live.encode(reply)
        if isinstance(reply, live.Reply) and not reply.ok:
            self.errors += 1
            log.warning("refused %s on %s: %s", reply.request, query.key_expr, reply.error[:300])
            query.reply_err(payload)
        else:
            query.reply(query.key_expr, payload)

    def _decode(self, query: zenoh.Query) -> live.LiveMessage:
        data = query.payload.to_bytes() if query.payload is not None else b""
        message = live.decode(data, max_bytes=live.MAX_REQUEST_BYTES)
        if type(message) not in live.REQUESTS:
            raise protocol.ProtocolError(f"message: {type(message).__name__} is not a request")
        return message

    def _on_server_query(self, query: zenoh.Query) -> None:
        name = "unknown"
        try:
            data = query.payload.to_bytes() if query.payload is not None else b""
            name = live.request_name(data)
            message = self._decode(query)
            if isinstance(message, live.ServerInfoRequest):
                info = live.ServerInfo(
                    self.server_id,
                    self.config.policy,
                    self.config.max_sessions,
                    tuple(self.sessions),
                    protocol.PROTOCOL_VERSION,
                )
                return self._reply(query, info)
            if not isinstance(message, live.OpenSession):
                raise protocol.ProtocolError(f"{name}: send session requests to {live.KEY_CONTROL}")
            session = self.open_session(message)
            reply = live.Reply(
                True,
                name,
                session_id=session.session_id,
                episode_id=session.episode_id,
                step=0,
                detail={
                    "server_id": self.server_id,
                    "grace_s": str(self.config.grace_s),
                    "episode_limit_s": str(self.config.episode_limit_s),
                    "session_key": session.access.key,
                    "invite": session.access.invite,
                    **session.episode_detail(),
                },
            )
            self._reply(query, reply)
        except Exception as exc:  # every failure becomes an error reply; the server carries on
            self._reply(query, live.Reply(False, name, error=_describe(exc)))

    def _on_session_query(self, query: zenoh.Query) -> None:
        name, session_id = "unknown", str(query.key_expr).split("/")[1]
        try:
            data = query.payload.to_bytes() if query.payload is not None else b""
            name = live.request_name(data)
            message = self._decode(query)
            if type(message) not in live.SESSION_REQUESTS:
                raise protocol.ProtocolError(f"{name}: send it to {live.KEY_SERVER_CONTROL}")
            if message.session_id != session_id:
                raise protocol.ProtocolError(
                    f"{name}.session_id: {message.session_id!r} does not match the key's {session_id!r}"
                )
            session = self.sessions.get(session_id)
            if session is None:
                raise KeyError(f"{name}.session_id: no session {session_id!r} on server {self.server_id}")
            session.access.check(message)  # before anything is touched
            step, detail = self._handle(session, message)
            reply = live.Reply(
                True, name, session_id=session_id, episode_id=session.episode_id, step=step, detail=detail
            )
            self._reply(query, reply)
        except Exception as exc:
            self._reply(query, live.Reply(False, name, error=_describe(exc), session_id=_safe_id(session_id)))

    def _handle(self, session: LiveSession, m: live.LiveMessage) -> tuple[int, dict[str, str]]:
        """Carries out one session request; returns the reply's step and detail."""
        if isinstance(m, live.Say | live.Teleop) and m.role not in session.human_roles:
            raise ValueError(
                f"{type(m).__name__}.role: {m.role!r} is played by the agent; human roles: {sorted(session.human_roles)}"
            )
        if isinstance(m, live.Say):
            text = live.normalise_text(m.text)
            if not text:
                raise ValueError("Say.text: nothing printable left after normalising; type some words")
            try:
                judged = self.stepper.call(lambda: session.judging(m.role, text), timeout_s=2.0)
            except Exception:  # a preview only: the line is said whether or not it could be judged ahead
                log.exception("session %s: could not preview the task check", session.session_id)
                judged = {}
            return session.say(m.role, text), {"text": text, "heard": heard_as(text), **judged}
        if isinstance(m, live.Teleop):
            action = AvatarAction(m.move, (float(m.look[0]), float(m.look[1])), m.grab)
            return session.teleop(m.role, action, m.steps), {}
        if isinstance(m, live.NewEpisode):
            room = session.room_for(m.seed, m.roomspec_json)  # sampled here, not on the stepper thread
            return 0, self.stepper.call(lambda: session.new_episode(m, room))
        if isinstance(m, live.EndEpisode):
            return session.world.step_count, self.stepper.call(lambda: session.end_episode(m))
        if isinstance(m, live.Pause):
            return session.world.step_count, self.stepper.call(lambda: session.set_paused(m.paused))
        if isinstance(m, live.DrawPrompt):
            return session.world.step_count, self.stepper.call(session.draw_prompt)
        if isinstance(m, live.JoinSession):
            session.access.players.add(m.client_id)
            session.clients.add(m.client_id)
            session.orphaned_since = None
            if m.role:
                self.stepper.call(lambda: session.human_roles.add(m.role) or {})
            roles = ",".join(sorted(session.human_roles))
            return session.world.step_count, {
                "human_roles": roles,
                "session_key": session.access.key,
                "episode_limit_s": str(self.config.episode_limit_s),
                **session.episode_detail(),
            }
        if isinstance(m, live.CloseSession):
            threading.Thread(target=self._close_session, args=(session.session_id,), daemon=True).start()
            return session.world.step_count, {"closing": "true"}
        raise protocol.ProtocolError(f"{type(m).__name__}: not a session request")


def _describe(exc: BaseException) -> str:
    text = str(exc) or type(exc).__name__
    if isinstance(exc, KeyError):
        text = str(exc.args[0]) if exc.args else text
    if not isinstance(exc, ValueError | KeyError | TimeoutError | PermissionError):
        text = f"{type(exc).__name__}: {text}"
    return text[:1000]


def _safe_id(text: str) -> str:
    return text if live.is_id(text) else ""
