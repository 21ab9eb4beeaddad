"""The server's default policy: the bundled checkpoint when one is bundled, else the scripted solver."""

from __future__ import annotations

import pytest

from agent_server.config import ServerConfig
from training.policies import default_dir


def test_auto_is_the_bundled_policy_when_there_is_one():
    bundled = (default_dir() / "model.safetensors").is_file()
    assert ServerConfig().policy == ("default" if bundled else "scripted")
    assert ServerConfig(policy="auto").policy == ServerConfig().policy
    assert ServerConfig(policy="scripted").policy == "scripted"


def test_an_unknown_policy_names_what_is_allowed(tmp_path):
    with pytest.raises(ValueError, match="ServerConfig.policy: 'nope'; allowed: auto, scripted"):
        ServerConfig(policy="nope")
