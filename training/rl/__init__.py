"""Imitation by reinforcement: V-trace, the GAIL reward model, interactive setter-solver training on Ray."""
