"""Playroom package."""
