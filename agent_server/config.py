"""`ServerConfig`: how an agent server listens, what it runs and where it records."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

POLICIES = ("auto", "scripted", "random", "idle", "default")
"""Solver policies by name (besides checkpoint directories); "auto" is the bundled policy ("default") when
`training/policies/default/` holds one, else the scripted solver."""
LOOPBACK_PREFIXES = tuple(
    f"{protocol}/{host}"
    for protocol in ("tcp", "tls", "udp", "quic")
    for host in ("127.", "localhost:", "[::1]:")
) + ("unixsock-stream/",)


def is_loopback(endpoint: str) -> bool:
    """Returns whether a Zenoh endpoint only accepts connections from this machine."""
    return endpoint.startswith(LOOPBACK_PREFIXES)


def resolve_auto_policy(role: str = "solver") -> str:
    """Returns "default" when a trained policy for `role` is bundled, else "scripted"."""
    from training.policies import has_default

    return "default" if has_default(role) else "scripted"


@dataclass(frozen=True)
class ServerConfig:
    """Settings of one agent server (one Zenoh session hosting up to `max_sessions` live sessions)."""

    listen: str = "tcp/127.0.0.1:7447"
    """Zenoh endpoint to listen on; loopback by default (see `allow_remote`)."""
    connect: str = ""
    """A Zenoh router (or peer) to connect to as well, e.g. tls/router.lan:7447, so clients that reach the
    router find this server (docs/networking.md); empty for none."""
    allow_remote: bool = False
    """Must be True to listen on a non-loopback endpoint (`--allow-remote`), so a typo never exposes a server."""
    zenoh_config: str = ""
    """Optional Zenoh JSON5 config file: TLS (`transport.link.tls`) and user/password authentication
    (`transport.auth.usrpwd`), see docs/networking.md; its mode and endpoints are replaced by `listen`."""
    policy: str = "auto"
    """The solver policy: one of `POLICIES` or a checkpoint directory ("auto" is resolved on creation)."""
    setter_policy: str = "auto"
    """Who sets when a person plays the solver: one of `POLICIES` or a checkpoint directory. "auto" is the
    bundled setter when `policy` is the bundled solver and a setter is bundled, random/idle when `policy`
    is, and otherwise the scripted setter (resolved on creation)."""
    reward_model: str = ""
    """A reward-model directory (`training.rl.discriminator.save_discriminator`: a GAIL discriminator) to
    host: each step's reward of the solver goes to viewers as `internals["reward"]`; empty for none."""
    max_sessions: int = 4
    """Concurrent live sessions; further `OpenSession` requests get a "server full" error reply."""
    record_dir: str = "out/sessions"
    """Each session is recorded to `record_dir/<session id>/`; empty disables recording."""
    control_hz: int = 30
    """Simulation steps per second of wall-clock time (the paper's 30 Hz)."""
    viewer_size: tuple[int, int] = (320, 240)
    """(width, height) of the JPEG frames published for viewers."""
    jpeg_quality: int = 80
    """JPEG quality of the viewer frames, 1-100."""
    grace_s: float = 30.0
    """How long a session without clients lives on (a reconnect resumes it) before its episode is saved."""
    episode_limit_s: float = 120.0
    """An episode nobody ends is saved with reason "timeout" after this long, and the next one starts
    (paper: language-game episodes last up to 2 minutes)."""
    setter_hold_s: float = 30.0
    """After an agent setter's first line in an episode, its further lines are held back (not said, not
    recorded) until this many seconds of play have passed since its last spoken line, or the solver has
    spoken since: a trained setter otherwise gives a new instruction every few seconds. 0 holds nothing
    back."""
    repeat_utterances: bool = False
    """Whether a trained agent may say again an utterance it already said since it last heard the other
    player (`training.agent.policy.Policy.say_repeats`). Off: the bundled solver otherwise repeats its answer
    to a question 20-40 times in 10 s (`tools/answer_repeats.py`), which a person sees and the probes, which
    end at the first answer, never measure. Ours, not the paper's; `--repeat-utterances` turns it on."""
    setter_prompts: tuple[str, ...] | None = None
    """The prompts an agent setter draws among when a person plays the solver and asks for none (`/new`
    without a prompt), with the paper's weights among them; None: every prompt a program judges (a trained
    setter: those it was trained on). Names of `sim.prompts.PROMPTS`, judged by a program."""
    seed: int = 0
    """Base seed: session k draws its room and policy seeds from `(seed, k)`; every seed is recorded."""
    server_id: str = ""
    """The server's id in keys and session ids; empty picks a random one."""

    def __post_init__(self) -> None:
        if not isinstance(self.listen, str) or "/" not in self.listen:
            raise ValueError(
                f"ServerConfig.listen: {self.listen!r}; need a Zenoh endpoint like tcp/127.0.0.1:7447"
            )
        if self.connect and "/" not in self.connect:
            raise ValueError(
                f"ServerConfig.connect: {self.connect!r}; need a Zenoh endpoint like tls/router.lan:7447"
            )
        if not is_loopback(self.listen) and not self.allow_remote:
            raise ValueError(
                f"ServerConfig.listen: {self.listen} accepts other machines; pass --allow-remote "
                "(and a --zenoh-config with TLS or user/password) to listen off loopback"
            )
        if self.zenoh_config and not Path(self.zenoh_config).is_file():
            raise ValueError(
                f"ServerConfig.zenoh_config: {self.zenoh_config!r} is not a file; pass a Zenoh JSON5 config "
                "file (see docs/networking.md) or leave it empty"
            )
        if self.policy == "auto":
            object.__setattr__(self, "policy", resolve_auto_policy())
        if self.policy not in POLICIES and not Path(self.policy).is_dir():
            raise ValueError(
                f"ServerConfig.policy: {self.policy!r}; allowed: {', '.join(POLICIES)} or a checkpoint directory"
            )
        if self.setter_policy == "auto":
            if self.policy in ("random", "idle"):
                setter = self.policy
            else:
                setter = resolve_auto_policy("setter") if self.policy == "default" else "scripted"
            object.__setattr__(self, "setter_policy", setter)
        if self.setter_policy not in POLICIES and not Path(self.setter_policy).is_dir():
            raise ValueError(
                f"ServerConfig.setter_policy: {self.setter_policy!r}; allowed: {', '.join(POLICIES)} or a "
                "checkpoint directory"
            )
        if self.reward_model and not all(
            (Path(self.reward_model) / name).is_file() for name in ("model.safetensors", "config.json")
        ):
            raise ValueError(
                f"ServerConfig.reward_model: {self.reward_model!r} holds no model.safetensors + config.json; "
                "pass a reward-model checkpoint (RUN/reward_model/checkpoints/step_N of a `kind: gail` run)"
            )
        if self.setter_prompts is not None:
            from sim.prompts import PROMPTS, judgeable

            bad = [p for p in self.setter_prompts if p not in PROMPTS or not judgeable(p)]
            if bad or not self.setter_prompts:
                raise ValueError(
                    f"ServerConfig.setter_prompts: {bad or '(none)'}; allowed: prompts a program judges, "
                    f"{[p for p in PROMPTS if judgeable(p)]}"
                )
        for name in ("max_sessions", "control_hz"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or not 1 <= value <= 240:
                raise ValueError(f"ServerConfig.{name}: {value!r}; need an int in 1..240")
        w, h = self.viewer_size
        if not (isinstance(w, int) and isinstance(h, int) and 64 <= w <= 1920 and 48 <= h <= 1080):
            raise ValueError(
                f"ServerConfig.viewer_size: {self.viewer_size!r}; need (w, h) within 64x48..1920x1080"
            )
        if not 1 <= self.jpeg_quality <= 100:
            raise ValueError(f"ServerConfig.jpeg_quality: {self.jpeg_quality!r}; need 1..100")
        if not self.grace_s >= 0 or not self.episode_limit_s > 0:
            raise ValueError("ServerConfig.grace_s must be >= 0 and episode_limit_s > 0 (seconds)")
        if not (isinstance(self.setter_hold_s, int | float) and 0 <= self.setter_hold_s <= 3600):
            raise ValueError(
                f"ServerConfig.setter_hold_s: {self.setter_hold_s!r}; need seconds in 0..3600 (0 holds nothing back)"
            )
        if self.server_id and not (
            len(self.server_id) <= 24 and all(c.isascii() and c.isalnum() for c in self.server_id)
        ):
            raise ValueError(f"ServerConfig.server_id: {self.server_id!r}; need 1-24 ASCII letters or digits")

    @property
    def period_s(self) -> float:
        """Returns the wall-clock duration of one step."""
        return 1.0 / self.control_hz
