"""docs/python_example.py runs to its end and draws its three pictures."""

import os
import re
import subprocess
import sys

from conftest import ROOT

PICTURES = ["python_paper_disc.png", "python_hemisphere_design.png", "python_cut_pattern.png"]


def test_example_script_runs_and_writes_its_pictures(tmp_path):
    env = dict(os.environ, KIRI_EXAMPLE_OUT=str(tmp_path))
    p = subprocess.run(
        [sys.executable, str(ROOT / "docs" / "python_example.py")],
        cwd=ROOT, env=env, capture_output=True, text=True, timeout=600,
    )  # fmt: skip
    assert p.returncode == 0, p.stderr
    assert re.search(r"H = [0-9.]+ mm, mode k = 2,", p.stdout), p.stdout  # the paper's two-fold mode
    # The design message and the structured result report the same verified distance, and
    # the run used the one cut count it was given.
    said = re.search(
        r"the best design \(n_c = 8\) is ([0-9.]+) mm RMS .* tolerance(, and not stable)?", p.stdout
    )
    structured = re.search(r"verified: ([0-9.]+) mm RMS, stable = (True|False)", p.stdout)
    assert said and structured, p.stdout
    assert said.group(1) == structured.group(1)
    assert (said.group(2) is None) == (structured.group(2) == "True"), p.stdout
    for name in PICTURES:
        data = (tmp_path / name).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000, name
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(PICTURES)
