"""Scripted players: an expert solver and a grounded setter that act only through `AvatarAction`s."""

from sim.scripted.config import SetterConfig, SolverConfig
from sim.scripted.episode import EpisodeResult, play_episode
from sim.scripted.setter import ScriptedSetter
from sim.scripted.solver import ScriptedSolver

__all__ = [
    "EpisodeResult",
    "ScriptedSetter",
    "ScriptedSolver",
    "SetterConfig",
    "SolverConfig",
    "play_episode",
]
