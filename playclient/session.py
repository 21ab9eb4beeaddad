"""`playclient.Session`: a live session driven from Python (the terminal client and the tests use it).

    with Session.connect("tcp/127.0.0.1:7447") as s:
        s.say("lift the red duck")
        s.wait_for(lambda st: "lift" in st.heard.get("solver", ""), timeout=2)
        s.end(verdict=True)

A second person joins with the owner's invite code (`s.invite`, which `/invite` shows in the terminal):
`Session.connect(endpoint, join=s.session_id, invite=code, human_role="solver")`. The session's secret key,
from the server's reply, rides on every request this class sends; requests without it are refused.

Imports only `recordings` (and zenoh): no MuJoCo, no torch, no simulator.
"""

from __future__ import annotations

import collections
import dataclasses
import json
import secrets
import socket
import threading
import time
from collections.abc import Callable

import zenoh

from recordings import live, protocol

RECENT_STEPS = 150
"""Steps `wait_for` can look back over (5 s at 30 Hz), in case the caller wakes late."""
GONE_CONFIRM_S = 0.5
"""After a liveliness token drops, wait this long and ask again before declaring the server gone."""


class SessionError(RuntimeError):
    """The server refused a request (its reason is the text) or did not answer."""


class ServerGone(SessionError):
    """The session's server stopped, crashed or became unreachable (its liveliness token dropped)."""


def client_config(connect: str, config_file: str = "") -> zenoh.Config:
    """Returns a client-mode Zenoh config that connects to `connect` only, with `config_file`'s settings
    (TLS root certificate, user/password; see docs/networking.md)."""
    try:
        config = zenoh.Config.from_file(config_file) if config_file else zenoh.Config()
    except zenoh.ZError as exc:
        raise SessionError(f"--zenoh-config {config_file}: not a valid Zenoh config ({exc})") from None
    config.insert_json5("mode", '"client"')
    config.insert_json5("connect/endpoints", json.dumps([connect]))
    config.insert_json5("scouting/multicast/enabled", "false")
    return config


class Session:
    """One attached client of a live session; see the module docstring."""

    def __init__(
        self,
        z: zenoh.Session,
        server_id: str,
        reply: live.Reply,
        client_id: str,
        role: str,
        endpoint: str = "",
        invite: str = "",
    ) -> None:
        self._z, self.server_id, self.client_id, self.role = z, server_id, client_id, role
        self.session_id = reply.session_id
        self.episode_id = reply.episode_id
        self.endpoint = endpoint
        """The Zenoh endpoint this client connected to (for the join command `/invite` prints)."""
        self.invite = reply.detail.get("invite", invite)
        """The session's invite code: whoever has it may join and drive the session (`invite_command`)."""
        self.episode_limit_s = float(reply.detail.get("episode_limit_s", 0.0))
        """Seconds before an unended episode times out (0: the server did not say)."""
        self._session_key = reply.detail.get("session_key", "")
        self.joined_episode = {
            k: reply.detail[k] for k in ("room_seed", "prompt", "modifier") if k in reply.detail
        }
        """The episode open when this client connected ("room_seed", "prompt", "modifier"), from the server's
        reply: its EpisodeStart went out before this client subscribed. Empty if the server did not say."""
        self.latest: live.LiveStep | None = None
        self.frames_received = 0
        self.steps_missed = 0
        self.latencies_ms: collections.deque[float] = collections.deque(maxlen=100_000)
        self.utterances: list[protocol.Utterance] = []
        self.task_checks: list[protocol.TaskCheck] = []
        self.episodes_ended: list[protocol.EpisodeEnd] = []
        self.episodes_started: list[protocol.EpisodeStart] = []
        self.listeners: list[Callable[[str, object], None]] = []
        """Called with (kind, message) for each message: kind "step", a protocol message's class name, or
        "gone" (message: the reason) when the server or the session disappears."""
        self.gone = ""
        """Why the session is gone ("" while it lives): every later request and wait raises `ServerGone`."""
        self._cond = threading.Condition()
        self._last_step: tuple[int, int] | None = None
        self._received = 0
        self._recent: collections.deque[tuple[int, live.LiveStep]] = collections.deque(maxlen=RECENT_STEPS)
        sid = self.session_id
        self._keep = [
            z.declare_subscriber(live.KEY_VIEWER.format(session=sid), self._on_view),
            z.declare_subscriber(protocol.KEY_UTTERANCE.format(session=sid), self._on_message),
            z.declare_subscriber(protocol.KEY_TASK_CHECK.format(session=sid), self._on_message),
            z.declare_subscriber(protocol.KEY_EPISODE_START.format(session=sid), self._on_message),
            z.declare_subscriber(protocol.KEY_EPISODE_END.format(session=sid), self._on_message),
            z.liveliness().declare_token(live.KEY_CLIENT_ALIVE.format(session=sid, client=client_id)),
            # Zenoh drops a token when its owner closes it or its link dies (a SIGKILLed server's socket
            # closes at once; a lost network after the transport lease, 10 s by default).
            z.liveliness().declare_subscriber(
                live.KEY_SERVER_ALIVE.format(server=server_id), self._on_alive, history=True
            ),
            z.liveliness().declare_subscriber(
                live.KEY_SESSION_ALIVE.format(session=sid), self._on_alive, history=True
            ),
        ]
        self.closed = False

    # ------------------------------------------------------------------------------- connecting
    @classmethod
    def connect(
        cls,
        endpoint: str = "tcp/127.0.0.1:7447",
        *,
        human_role: str = "setter",
        seed: int | None = None,
        prompt: str = "",
        join: str = "",
        invite: str = "",
        timeout: float = 15.0,
        config_file: str = "",
        server_id: str = "",
    ) -> Session:
        """Connects to `endpoint` (a server, or a Zenoh router many servers reach) and opens a session on
        server `server_id` (default: the first that answers), or joins session `join` as `human_role` with
        its owner's `invite` code."""
        z = _open(endpoint, config_file, timeout)
        try:
            server_id = _find_server(z, timeout, server_id or (join.rsplit("-", 1)[0] if join else ""))
            client_id = "c" + secrets.token_hex(4)
            if join:
                request = live.JoinSession(join, client_id, human_role, invite)
                reply = _request(z, live.KEY_CONTROL.format(session=join), request, timeout)
            else:
                request = live.OpenSession(client_id, human_role, seed, prompt)
                reply = _request(z, live.KEY_SERVER_CONTROL.format(server=server_id), request, timeout)
            return cls(z, server_id, reply, client_id, human_role, endpoint, invite)
        except BaseException:
            z.close()
            raise

    def close(self, end_session: bool = True) -> None:
        """Leaves: with `end_session` the server saves the open episode and closes the session now."""
        if self.closed:
            return
        self.closed = True
        try:
            if end_session and not self.gone:
                self.request(live.CloseSession(self.session_id, self.client_id), timeout=10.0)
        finally:
            for entity in self._keep:
                try:
                    entity.undeclare()
                except Exception:
                    pass
            self._z.close()

    def __enter__(self) -> Session:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # ------------------------------------------------------------------------------- requests
    def request(self, message: live.LiveMessage, timeout: float = 10.0) -> live.Reply:
        """Sends a session request and returns the server's reply; raises SessionError on refusal.

        A request on this session that carries no session key gets this session's key.
        """
        if self.gone:
            raise ServerGone(self.gone)
        if getattr(message, "session_key", None) == "" and message.session_id == self.session_id:
            message = dataclasses.replace(message, session_key=self._session_key)
        return _request(self._z, live.KEY_CONTROL.format(session=self.session_id), message, timeout)

    def invite_command(self) -> str:
        """Returns the `playroom play` command line that joins this session as the other role."""
        other = "solver" if self.role == "setter" else "setter"
        connect = f"--connect {self.endpoint} " if self.endpoint else ""
        return f"playroom play {connect}--join {self.session_id} --invite {self.invite} --role {other}"

    def send_raw(self, payload: bytes, timeout: float = 5.0, session_id: str = "") -> live.Reply:
        """Sends raw bytes as a request to this (or another) session, for fault tests; returns the reply."""
        key = live.KEY_CONTROL.format(session=session_id or self.session_id)
        return _request(self._z, key, payload, timeout)

    def say(self, text: str) -> live.Reply:
        """Says `text` as this client's role; the reply's `step` is the step whose action carries it."""
        return self.request(live.Say(self.session_id, self.role, text))

    def teleop(
        self, move: int = 0, look: tuple[float, float] = (0.0, 0.0), grab: bool = False, steps: int = 1
    ) -> live.Reply:
        """Drives this client's avatar: `move`/`look` held for `steps` steps, `grab` toggled once."""
        return self.request(
            live.Teleop(self.session_id, self.role, move, (float(look[0]), float(look[1])), grab, steps)
        )

    def new_episode(
        self,
        seed: int | None = None,
        prompt: str = "",
        draw_prompt: bool = False,
        roomspec_json: str = "",
        human_role: str = "",
    ) -> live.Reply:
        """Starts a new episode (the current one is saved as "abort")."""
        reply = self.request(
            live.NewEpisode(self.session_id, seed, prompt, draw_prompt, roomspec_json, human_role)
        )
        self.episode_id = reply.episode_id
        if human_role:
            self.role = human_role
        return reply

    def end(self, verdict: bool | None, success_step: int | None = None) -> live.Reply:
        """Ends the episode with the human's verdict (True: /done, False: /fail); the next one starts."""
        reply = self.request(live.EndEpisode(self.session_id, verdict, success_step))
        self.episode_id = reply.episode_id
        return reply

    def pause(self, paused: bool = True) -> live.Reply:
        """Pauses (or resumes) the simulation."""
        return self.request(live.Pause(self.session_id, paused))

    def draw_prompt(self) -> live.Reply:
        """Draws a language-game prompt for the human setter; it is in `reply.detail["prompt"]`."""
        return self.request(live.DrawPrompt(self.session_id))

    # ------------------------------------------------------------------------------- observing
    @property
    def received(self) -> int:
        """Steps received so far: a mark for `wait_for(since=...)`, taken before an action."""
        with self._cond:
            return self._received

    def wait_for(
        self, predicate: Callable[[live.LiveStep], bool], timeout: float = 5.0, since: int | None = None
    ) -> live.LiveStep:
        """Returns the first step (the latest, or one received from now on) for which `predicate` holds;
        TimeoutError if none comes in time, `ServerGone` as soon as the server or session disappears.

        Every step received while waiting is tested, not only the newest when the caller wakes: a step
        that holds for one step only (what the solver heard) is not missed when steps arrive in a burst.
        With `since` (a `received` mark), every step received after the mark counts too, as far back as
        the session keeps them (`RECENT_STEPS`), so a step that came between an action and this call is
        not missed either.
        """
        deadline = time.monotonic() + timeout
        with self._cond:
            start = self._received - 1 if since is None else min(since, self._received - 1)
            step, checked = self.latest, start  # the latest counts too
            while True:
                if self.gone:
                    raise ServerGone(self.gone)
                for number, candidate in list(self._recent):
                    if number > checked:
                        checked, step = number, candidate
                        if predicate(candidate):
                            return candidate
                left = deadline - time.monotonic()
                if left <= 0:
                    raise TimeoutError(
                        f"wait_for: condition not met within {timeout} s (last step {step and step.step})"
                    )
                self._cond.wait(left)

    def frames(self) -> dict[str, bytes]:
        """Returns the latest JPEG frame of each view ("solver", "setter", "overhead")."""
        return dict(self.latest.frames) if self.latest is not None else {}

    def _on_view(self, sample: zenoh.Sample) -> None:
        received = time.time()
        try:
            step = live.decode(sample.payload.to_bytes())
        except protocol.ProtocolError:
            return
        if not isinstance(step, live.LiveStep):
            return
        if not step.paused:
            self.latencies_ms.append((received - step.sent_unix_s) * 1e3)
            last = self._last_step
            if last is not None and last[0] == step.episode_id and step.step > last[1] + 1:
                self.steps_missed += step.step - last[1] - 1
            self._last_step = (step.episode_id, step.step)
            self.frames_received += 1
        with self._cond:
            self.latest = step
            self._received += 1
            self._recent.append((self._received, step))
            self._cond.notify_all()
        self._notify("step", step)

    def _on_alive(self, sample: zenoh.Sample) -> None:
        if sample.kind == zenoh.SampleKind.DELETE and not self.closed and not self.gone:
            # Confirm off zenoh's callback thread: a route change (peers meeting behind a router) can
            # drop and re-announce a token, which is no reason to give up.
            key = str(sample.key_expr)
            threading.Thread(target=self._confirm_gone, args=(key,), daemon=True).start()

    def _confirm_gone(self, key: str) -> None:
        time.sleep(GONE_CONFIRM_S)
        try:
            if any(r.ok is not None for r in self._z.liveliness().get(key, timeout=GONE_CONFIRM_S)):
                return
        except Exception:  # the session is closing, or zenoh is down: either way the token is gone
            pass
        if self.closed:
            return
        if key.startswith(live.KEY_SERVER_ALIVE.format(server="")):
            reason = f"server gone: server {self.server_id} stopped, crashed or became unreachable"
        else:
            reason = f"server gone: session {self.session_id} was closed by its server, or the server stopped"
        with self._cond:
            first = not self.gone
            if first or reason.startswith("server gone: server"):  # the more telling reason wins
                self.gone = reason + " (its liveliness token dropped)"
            self._cond.notify_all()
        if first:
            self._notify("gone", self.gone)

    def _on_message(self, sample: zenoh.Sample) -> None:
        try:
            message = protocol.decode(sample.payload.to_bytes())
        except protocol.ProtocolError:
            return
        if isinstance(message, protocol.Utterance):
            self.utterances.append(message)
        elif isinstance(message, protocol.TaskCheck):
            self.task_checks.append(message)
        elif isinstance(message, protocol.EpisodeEnd):
            self.episodes_ended.append(message)
        elif isinstance(message, protocol.EpisodeStart):
            self.episodes_started.append(message)
            self.episode_id = message.episode_id
        self._notify(type(message).__name__, message)

    def _notify(self, kind: str, message: object) -> None:
        for listener in list(self.listeners):
            try:
                listener(kind, message)
            except Exception:  # a viewer's bug must not stop the subscriber
                pass


REFUSALS_BEFORE_GIVING_UP = 3
"""Failed opens, while the endpoint's port accepts connections, before the client says it was refused
(a starting server may accept on its socket a moment before it can complete a Zenoh handshake)."""


def _open(endpoint: str, config_file: str, timeout: float) -> zenoh.Session:
    """Returns a Zenoh session connected to `endpoint`, retrying while a server starts up.

    When the port accepts connections but Zenoh's handshake keeps failing, the server is there and refuses
    us (wrong user/password, a certificate we do not trust, TLS against plain TCP): say so at once.
    """
    config = client_config(endpoint, config_file)
    deadline, refusals = time.monotonic() + timeout, 0
    while True:
        try:
            return zenoh.open(config)
        except zenoh.ZError as exc:
            refusals = refusals + 1 if _port_open(endpoint) else 0
            if refusals >= REFUSALS_BEFORE_GIVING_UP:
                how = f"--zenoh-config {config_file}" if config_file else "no --zenoh-config"
                raise SessionError(
                    f"{endpoint} refused the connection: wrong user/password, a server certificate not "
                    f"signed by our root_ca_certificate, or TLS on one side only (check {how}; "
                    "docs/networking.md)"
                ) from None
            if time.monotonic() > deadline:
                raise SessionError(f"could not connect to {endpoint} within {timeout} s ({exc})") from None
            time.sleep(0.2)


def _port_open(endpoint: str) -> bool:
    """Returns whether a tcp/tls/quic endpoint's host accepts a TCP connection on its port."""
    protocol, _, address = endpoint.partition("/")
    host, _, port = address.split("#", 1)[0].split("?", 1)[0].rpartition(":")
    if protocol not in ("tcp", "tls") or not port.isdigit():
        return False
    try:
        with socket.create_connection((host.strip("[]"), int(port)), timeout=1.0):
            return True
    except OSError:
        return False


def _find_server(z: zenoh.Session, timeout: float, server_id: str = "") -> str:
    """Returns the id of server `server_id` (any server when empty) once its liveliness token is seen."""
    if server_id and not live.is_id(server_id):
        raise SessionError(f"server id {server_id!r}: need ASCII letters and digits")
    deadline = time.monotonic() + timeout
    while True:
        for reply in z.liveliness().get(live.KEY_SERVER_ALIVE.format(server=server_id or "*"), timeout=1.0):
            if reply.ok is not None:
                return str(reply.ok.key_expr).rsplit("/", 1)[-1]
        if time.monotonic() > deadline:
            which = f"server {server_id!r}" if server_id else "Playroom server"
            raise SessionError(f"no {which} answered within {timeout} s; is `playroom serve` running there?")
        time.sleep(0.1)


def _request(z: zenoh.Session, key: str, message: live.LiveMessage | bytes, timeout: float) -> live.Reply:
    payload = message if isinstance(message, bytes) else live.encode(message)
    for reply in z.get(key, payload=payload, timeout=timeout):
        sample = reply.ok if reply.ok is not None else reply.err
        try:
            answer = live.decode(sample.payload.to_bytes())
        except protocol.ProtocolError as exc:
            raise SessionError(f"{key}: unreadable reply ({exc})") from exc
        if isinstance(answer, live.Reply) and not answer.ok:
            raise SessionError(answer.error)
        if isinstance(answer, live.Reply):
            return answer
    raise SessionError(f"{key}: no reply within {timeout} s (unknown session, or the server is gone)")
