"""The interactive terminal: a prompt_toolkit prompt with history, completion and a status line, and teleop."""

from __future__ import annotations

from pathlib import Path

from prompt_toolkit import PromptSession
from prompt_toolkit.application import Application
from prompt_toolkit.completion import WordCompleter
from prompt_toolkit.history import FileHistory
from prompt_toolkit.key_binding import KeyBindings
from prompt_toolkit.layout import Layout
from prompt_toolkit.layout.containers import Window
from prompt_toolkit.layout.controls import FormattedTextControl
from prompt_toolkit.patch_stdout import patch_stdout

from playclient.commands import COMMANDS, TELEOP_KEYS, Commands

TELEOP_HOLD_STEPS = 6
"""A key press holds its move for 0.2 s at 30 Hz; key repeat keeps a held key moving smoothly."""
_KEYS_LOOK = {"left": (-0.6, 0.0), "right": (0.6, 0.0), "up": (0.0, 0.5), "down": (0.0, -0.5)}


def run_terminal(commands: Commands, history_path: Path) -> None:
    """Reads lines until /quit, Ctrl-D or Ctrl-C."""
    history_path.parent.mkdir(parents=True, exist_ok=True)
    words = [*COMMANDS, "solver", "setter"]
    prompt = PromptSession(
        history=FileHistory(str(history_path)),
        completer=WordCompleter(words, sentence=True),
        bottom_toolbar=commands.status,
        refresh_interval=0.5,
    )

    def on_gone(kind: str, message: object) -> None:  # leave the prompt at once (from zenoh's thread)
        app = prompt.app
        loop = getattr(app, "loop", None)
        if kind == "gone" and app.is_running and loop is not None:
            loop.call_soon_threadsafe(lambda: app.exit(exception=EOFError()))

    commands.session.listeners.append(on_gone)
    with patch_stdout():
        while not commands.session.gone:
            try:
                line = prompt.prompt(f"{commands.session.role}> ")
            except (EOFError, KeyboardInterrupt):
                return
            if line.strip() == "/teleop":
                teleop(commands)
                continue
            if not commands.run(line):
                return


def teleop(commands: Commands) -> None:
    """Drives the human's avatar from the keyboard until Esc or Enter."""
    from recordings.protocol import MOVES

    session, bindings = commands.session, KeyBindings()
    for key, move in TELEOP_KEYS.items():

        @bindings.add(key)
        def _(event, move=move):
            session.teleop(move=MOVES.index(move), steps=TELEOP_HOLD_STEPS)

    for key, look in _KEYS_LOOK.items():

        @bindings.add(key)
        def _(event, look=look):
            session.teleop(look=look, steps=3)

    @bindings.add(" ")
    def _(event):
        session.teleop(grab=True)

    @bindings.add("escape")
    @bindings.add("enter")
    @bindings.add("c-c")
    def _(event):
        event.app.exit()

    text = FormattedTextControl(
        lambda: (
            "teleop: WASD move, arrows look, space grab/drop, Esc or Enter to type again\n"
            + commands.status()
        )
    )
    Application(layout=Layout(Window(text)), key_bindings=bindings, refresh_interval=0.5).run()
