"""kiri.simulate against `kiri-design simulate`: the same summary.json numbers bit for bit,
the same shape files byte for byte, and the arrays' shapes and types."""

import json
import math

import numpy as np
import pytest

import kiri
from conftest import HEMISPHERE, PAPER, ROOT, run_cli, without_times


def bitwise_equal(a, b, path="summary"):
    """Asserts two parsed JSON documents are equal, floats compared by their bits."""
    assert type(a) is type(b), f"{path}: {type(a).__name__} vs {type(b).__name__}"
    if isinstance(a, dict):
        assert a.keys() == b.keys(), f"{path}: keys {sorted(a.keys() ^ b.keys())}"
        for k in a:
            bitwise_equal(a[k], b[k], f"{path}.{k}")
    elif isinstance(a, list):
        assert len(a) == len(b), f"{path}: lengths {len(a)} vs {len(b)}"
        for i, (x, y) in enumerate(zip(a, b)):
            bitwise_equal(x, y, f"{path}[{i}]")
    elif isinstance(a, float):
        assert a.hex() == b.hex(), f"{path}: {a!r} vs {b!r}"
    else:
        assert a == b, f"{path}: {a!r} vs {b!r}"


@pytest.fixture(scope="module")
def paper_pair(cli, tmp_path_factory):
    """The paper disc at λ = 1.05 on a 1.5 mm mesh with the hemisphere target, by the CLI
    and by the package (saved to a directory of its own)."""
    out = tmp_path_factory.mktemp("cli-simulate")
    run_cli(
        cli, "simulate", "--design", str(PAPER), "--lambda", "1.05", "--edge-mm", "1.5",
        "--target", str(HEMISPHERE), "--quiet", "--out", str(out),
    )  # fmt: skip
    r = kiri.simulate(PAPER, lambda_=1.05, edge_mm=1.5, target=str(HEMISPHERE))
    saved = r.save(tmp_path_factory.mktemp("py-simulate"))
    return out, r, saved


def test_summary_matches_the_cli_bit_for_bit(paper_pair):
    out, r, _ = paper_pair
    cli_summary = json.loads((out / "summary.json").read_text())
    bitwise_equal(without_times(r.summary), without_times(cli_summary))
    assert r.summary["target_distance"]["rms_mm"] > 0
    assert r.energy == cli_summary["energy"] and r.stable is cli_summary["stable"]


def test_shape_files_match_the_cli_byte_for_byte(paper_pair):
    out, _, saved = paper_pair
    for name in ("shape.obj", "shape.vtk"):
        assert (saved / name).read_bytes() == (out / name).read_bytes(), name
    # summary.json differs only in the wall times.
    a = json.loads((saved / "summary.json").read_text())
    b = json.loads((out / "summary.json").read_text())
    bitwise_equal(without_times(a), without_times(b))


def test_arrays_have_the_documented_shapes_and_types(paper_pair):
    out, r, _ = paper_pair
    n, m = r.summary["vertices"], r.summary["faces"]
    assert r.vertices.shape == (n, 3) and r.vertices.dtype == np.float64
    assert r.displacements.shape == (n, 3) and r.displacements.dtype == np.float64
    assert r.reference_vertices.shape == (n, 2) and r.reference_vertices.dtype == np.float64
    assert r.faces.shape == (m, 3) and r.faces.dtype == np.int64
    assert r.coverage.shape == (m,) and r.coverage.dtype == np.float64
    assert r.faces.min() == 0 and r.faces.max() == n - 1
    assert set(np.unique(r.coverage)) <= {0.0, 1.0} and r.coverage.min() == 0.0
    # The vertices are shape.obj's (written with enough digits to read back exactly).
    obj = [l.split() for l in (out / "shape.obj").read_text().splitlines()]
    v = np.array([[float(x) for x in l[1:]] for l in obj if l and l[0] == "v"])
    f = np.array([[int(x) - 1 for x in l[1:]] for l in obj if l and l[0] == "f"])
    assert np.array_equal(f, r.faces)
    assert np.max(np.abs(v - r.vertices)) < 1e-9


def test_design_dict_equals_design_file(paper_pair):
    _, r, _ = paper_pair
    design = json.loads(PAPER.read_text())
    d = kiri.simulate(design, lambda_=1.05, edge_mm=1.5)
    assert d.energy.hex() == r.energy.hex()
    assert np.array_equal(d.vertices, r.vertices)
    assert "target_distance" not in d.summary
    assert math.isclose(d.summary["height_mm"], 4.0616, abs_tol=5e-5)
