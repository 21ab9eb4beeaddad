"""README.md's dependency direction ("Layout"), checked three ways: import-linter, a fresh interpreter, the source."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from imports_testlib import imports_of, package_modules

ROOT = Path(__file__).resolve().parents[1]


def test_import_linter_contracts_hold():
    lint = shutil.which("lint-imports", path=str(Path(sys.executable).parent))
    if lint is None:
        pytest.skip("import-linter is not installed (pip install -e '.[dev]')")
    result = subprocess.run([lint], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stdout + result.stderr


@pytest.mark.parametrize(
    ("package", "forbidden"),
    [
        ("playclient", ["torch", "mujoco", "sim", "training", "agent_server"]),
        ("recordings", ["torch", "mujoco", "sim", "training", "agent_server", "playclient"]),
        ("sim", ["torch", "recordings", "training", "agent_server", "playclient"]),
    ],
)
def test_importing_a_package_loads_nothing_it_must_not(package, forbidden):
    code = f"import sys, {package}; print(' '.join(m for m in {forbidden!r} if m in sys.modules))"
    result = subprocess.run(
        [sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=120
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == ""


def test_agent_server_takes_only_policies_from_training():
    # import-linter cannot say "only this module of that package", so this reads the imports itself, the
    # ones inside functions too. What both need that is not a policy goes below them (recordings, sim).
    training = package_modules("training")
    taken = []
    for name, path in package_modules("agent_server").items():
        for module, line in imports_of(name, path, training).items():
            if module != "training.policies" and not module.startswith("training.policies."):
                taken.append(f"{path.relative_to(ROOT)}:{line} imports {module}")
    assert not taken, "agent_server may import only training.policies from training:\n" + "\n".join(taken)


def test_a_gail_config_and_its_reward_model_resolve_without_torch():
    # The `playroom` parser may import training.rl.config: it and the discriminator's config stay torch-free.
    code = (
        "import sys\n"
        "from training.rl.config import GailTrainConfig\n"
        "config = GailTrainConfig.from_yaml('configs/train/bga_small.yaml').discriminator_config()\n"
        "print('torch' in sys.modules, config.window)"
    )
    result = subprocess.run(
        [sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=120
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout.split()[0] == "False"
