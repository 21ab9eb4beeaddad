"""Unroll caches beside sessions: the same arrays as `UnrollDataset`, built once, keyed by settings."""

from __future__ import annotations

import pytest
import torch

from recordings.reader import SessionReader
from recordings.unroll import UnrollConfig
from training.agent import session_cache
from training.agent.data import UnrollDataset
from training.generate import GenerateConfig, generate, session_of


@pytest.fixture(scope="module")
def session(tmp_path_factory):
    root = tmp_path_factory.mktemp("demos")
    generate(GenerateConfig(out=str(root), episodes=2, seed=2, prompts=("go",)), progress=False)
    return root / session_of(0)


def test_a_cached_session_gives_the_datasets_unrolls(session):
    config = UnrollConfig(length=8)
    direct = UnrollDataset(list(SessionReader(session)), config, referents=True)
    (cache,) = session_cache.prepare([session], config, 16, True)
    assert cache.parent.name == session_cache.CACHE_DIR and cache.parent.parent == session
    cached = session_cache.CachedUnrolls([cache])
    assert len(cached) == len(direct)
    torch.testing.assert_close(cached.candidates, direct.candidates, rtol=0, atol=0)
    for i in range(len(direct)):
        a, b = direct[i], cached[i]
        assert sorted(a) == sorted(b)
        for key in a:
            torch.testing.assert_close(b[key], a[key], rtol=0, atol=0, msg=key)


def test_caches_are_built_once_and_keyed_by_settings(session):
    config = UnrollConfig(length=8)
    first = session_cache.build(session, config, 16, False)
    stamp = (first / "meta.json").stat().st_mtime_ns
    assert session_cache.build(session, config, 16, False) == first
    assert (first / "meta.json").stat().st_mtime_ns == stamp, "an existing cache is not rebuilt"
    assert session_cache.build(session, UnrollConfig(length=9), 16, False) != first
    assert session_cache.build(session, config, 16, True) != first
    assert not list(first.parent.glob(".*.tmp")), "no half-built cache is left behind"
