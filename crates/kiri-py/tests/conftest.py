"""Fixtures of the `kiri` tests: the repository, the `kiri-design` binary (the reference the
package must match bit for bit), and runs of it shared by several tests."""

import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[3]
PAPER = ROOT / "targets" / "designs" / "paper-kirigami.json"
HEMISPHERE = ROOT / "targets" / "hemisphere.obj"

#: The coarse hemisphere design of the tests (about 10 s): one cut count, few SQP steps.
COARSE_DESIGN = dict(
    n_c=(8, 8),
    polish=1,
    first_round=2,
    finalists=1,
    max_iterations=3,
    edge_mm=3.0,
    verify_edge_mm=2.0,
    screen_edge_mm=3.2,
)
COARSE_DESIGN_ARGS = [
    "--n-c", "8:8", "--polish", "1", "--first-round", "2", "--finalists", "1",
    "--max-iterations", "3", "--edge-mm", "3", "--verify-edge-mm", "2",
    "--screen-edge-mm", "3.2",
]  # fmt: skip


@pytest.fixture(scope="session")
def cli() -> Path:
    """The `kiri-design` binary: $KIRI_DESIGN_BIN, else target/release/kiri-design (built
    with cargo if missing, so that the comparisons never silently skip)."""
    env = os.environ.get("KIRI_DESIGN_BIN")
    if env:
        return Path(env)
    path = ROOT / "target" / "release" / "kiri-design"
    if not path.exists():
        subprocess.run(
            ["cargo", "build", "--release", "-q", "-p", "kiri-cli"], cwd=ROOT, check=True
        )
    return path


def run_cli(cli: Path, *args: str, expect: int = 0) -> subprocess.CompletedProcess:
    """Runs the CLI from the repository root; checks its exit status."""
    p = subprocess.run(
        [str(cli), *args], cwd=ROOT, capture_output=True, text=True, timeout=900
    )
    assert p.returncode == expect, f"exit {p.returncode}: {p.stderr}"
    return p


@pytest.fixture(scope="session")
def cli_design(cli, tmp_path_factory) -> Path:
    """The CLI's coarse hemisphere design (exit status 3: above the tolerance)."""
    out = tmp_path_factory.mktemp("cli-design")
    run_cli(
        cli, "design", "--target", str(HEMISPHERE), *COARSE_DESIGN_ARGS,
        "--quiet", "--out", str(out), expect=3,
    )  # fmt: skip
    return out


def without_times(value):
    """`value` without the fields that hold wall-clock times (they differ run to run)."""
    if isinstance(value, dict):
        return {
            k: without_times(v)
            for k, v in value.items()
            if k not in ("wall_s", "timings", "phases")
        }
    if isinstance(value, list):
        return [without_times(v) for v in value]
    return value
