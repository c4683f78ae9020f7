"""kiri.design on a coarse mesh against `kiri-design design`: the same design.json (wall
times aside), the same files from save(), and the result's arrays."""

import json

import numpy as np
import pytest

import kiri
from conftest import COARSE_DESIGN, HEMISPHERE, without_times


@pytest.fixture(scope="module")
def coarse(tmp_path_factory):
    r = kiri.design(str(HEMISPHERE), **COARSE_DESIGN)
    return r, r.save(tmp_path_factory.mktemp("py-design"))


def test_design_json_matches_the_cli(coarse, cli_design):
    r, _ = coarse
    cli = json.loads((cli_design / "design.json").read_text())
    assert without_times(r.design) == without_times(cli)
    # Floats compared exactly: == on Python floats is bitwise for non-NaN values.
    assert r.design["lambda"] == cli["lambda"]
    assert r.design["pattern"] == cli["pattern"]


def test_save_writes_the_cli_files(coarse, cli_design):
    _, saved = coarse
    names = sorted(p.name for p in saved.iterdir())
    assert names == sorted(p.name for p in cli_design.iterdir())
    assert {"design.json", "cuts.svg", "cuts.dxf", "shape.obj", "shape.vtk", "history.csv"} <= set(names)
    for name in ("cuts.svg", "cuts.dxf", "shape.obj", "shape.vtk"):
        assert (saved / name).read_bytes() == (cli_design / name).read_bytes(), name


def test_result_arrays_and_verdict(coarse):
    r, _ = coarse
    v, f = r.shape
    assert v.dtype == np.float64 and v.shape[1] == 3
    assert f.dtype == np.int64 and f.shape[1] == 3 and f.max() == len(v) - 1
    assert r.distances.shape == (len(v),) and r.distances.dtype == np.float64
    assert r.distances.min() >= 0.0
    # Above the 5% tolerance on this coarse mesh: reported as the CLI's exit status 3 does.
    assert r.reached is False and r.status == 3
    assert r.message.startswith("the best design (n_c = 8) is ")
    assert r.result["n_c"] == 8


def test_design_from_arrays_equals_design_from_file(coarse):
    r, _ = coarse
    verts, faces = [], []
    for line in HEMISPHERE.read_text().splitlines():
        p = line.split()
        if p and p[0] == "v":
            verts.append([float(x) for x in p[1:4]])
        elif p and p[0] == "f":
            faces.append([int(x.split("/")[0]) - 1 for x in p[1:4]])
    a = kiri.design((np.array(verts), np.array(faces)), **COARSE_DESIGN)
    # The OBJ reader orders and merges the vertices its own way, so the search sees the
    # same surface up to round-off: the same pattern, λ and R to 1e-9.
    assert a.design["pattern"]["n_c"] == r.design["pattern"]["n_c"] == 8
    for key in ("lambda", "radius_mm"):
        assert abs(a.design[key] - r.design[key]) <= 1e-9 * abs(r.design[key]), key
    assert a.result["target"] == "(vertices, faces)"
    with pytest.raises(ValueError, match=r"\(n, 3\)"):
        kiri.design((np.zeros((4, 2)), np.zeros((2, 3), dtype=int)))
