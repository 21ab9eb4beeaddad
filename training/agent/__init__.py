"""The paper's agent: configuration (no torch), network, losses, the acting policy and its benchmark.

Import the submodules directly (`training.agent.modeling`, ...); this package imports nothing so that the
`playroom` parser stays light.
"""
