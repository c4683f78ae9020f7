"""Each kind of error: bad input → ValueError (or TypeError) with the CLI's message, a failed
solve → SolveError with its diagnostics, Ctrl-C → KeyboardInterrupt mid-solve."""

import json
import os
import signal
import threading
import time

import pytest

import kiri
from conftest import PAPER, run_cli

PAPER_DICT = {
    "kind": "bilayer",
    "radius_mm": 20,
    "layers": "paper-vhb",
    "lambda": 1.2,
    "pattern": {"n_c": 10, "gap_rad": 0.1, "inner_ratio": 0.4},
    "mesh": {"edge_mm": 2.0},
}


def cli_error(cli, *args, expect):
    """The CLI's error message (stderr's `error: ` line without the prefix)."""
    p = run_cli(cli, *args, expect=expect)
    lines = [l for l in p.stderr.splitlines() if l.startswith("error: ")]
    assert lines, p.stderr
    return lines[-1][len("error: ") :]


def test_bad_override_is_a_value_error_with_the_cli_message(cli, tmp_path):
    cli_msg = cli_error(
        cli, "simulate", "--design", str(PAPER), "--kappa0", "0.1",
        "--out", str(tmp_path), expect=2,
    )  # fmt: skip
    with pytest.raises(ValueError) as e:
        kiri.simulate(PAPER, kappa0=0.1)
    assert str(e.value) == cli_msg


def test_bad_tolerance_and_invalid_design_are_value_errors(cli, tmp_path):
    cli_msg = cli_error(
        cli, "simulate", "--design", str(PAPER), "--tol", "2",
        "--out", str(tmp_path), expect=2,
    )  # fmt: skip
    with pytest.raises(ValueError) as e:
        kiri.simulate(PAPER, tol=2.0)
    assert str(e.value) == cli_msg == "--tol must lie in (0, 1) (got 2)"
    with pytest.raises(ValueError, match="lambda"):
        kiri.simulate(dict(PAPER_DICT, **{"lambda": 5.0}))
    with pytest.raises(ValueError, match="missing field `radius_mm`"):
        kiri.simulate({"kind": "bilayer", "layers": "paper-vhb", "lambda": 1.1})
    with pytest.raises(ValueError, match="no-such.json"):
        kiri.simulate("no-such.json")
    uncut = {"kind": "bilayer", "radius_mm": 20, "layers": "paper-vhb", "lambda": 1.1}
    with pytest.raises(ValueError, match="n_c ≥ 3"):
        kiri.branches(uncut, 1.0, 1.1, model="sector")


def test_wrong_argument_types_are_type_errors():
    with pytest.raises(TypeError):
        kiri.simulate(42)
    with pytest.raises(TypeError, match="unexpected keyword argument 'colour'"):
        kiri.design(str(PAPER.parent.parent / "hemisphere.obj"), colour="red")


def test_failed_solve_is_a_solve_error_with_the_cli_diagnostics(cli, tmp_path):
    # One Newton iteration per step (and per snap-through attempt), no step below 0.1: fails
    # at once.
    solver = {
        "newton": {"max_iterations": 1},
        "continuation": {"max_step": 0.2, "min_step": 0.1, "jump_iterations": 1},
    }
    design = dict(PAPER_DICT, solver=solver)
    path = tmp_path / "one-iteration.json"
    path.write_text(json.dumps(design))
    cli_msg = cli_error(cli, "simulate", "--design", str(path), "--out", str(tmp_path / "o"), expect=1)
    cli_summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    with pytest.raises(kiri.SolveError) as e:
        kiri.simulate(design)
    assert isinstance(e.value, RuntimeError)
    assert str(e.value) == cli_msg
    assert str(e.value).startswith("simulation failed: continuation failed at lambda")
    assert e.value.diagnostics == cli_summary
    assert e.value.diagnostics["converged"] is False


def test_critical_not_found_is_a_solve_error_with_the_cli_message(cli):
    cli_msg = cli_error(
        cli, "critical", "--design", str(PAPER), "--param", "lambda", "--edge-mm", "3",
        "--max", "1.03", expect=1,
    )  # fmt: skip
    with pytest.raises(kiri.SolveError) as e:
        kiri.critical(PAPER, edge_mm=3.0, max=1.03)
    assert str(e.value) == cli_msg == "no loss of stability found up to 1.03"
    with pytest.raises(ValueError) as e:
        kiri.critical(PAPER, param="kappa0")
    assert str(e.value) == "--param kappa0 needs a uniform design"


def _interrupt_with_keyboard_interrupt():
    """Python's own SIGINT handler, whatever the runner inherited (a shell starts background
    jobs with SIGINT ignored, and then Ctrl-C never reaches Python)."""
    signal.signal(signal.SIGINT, signal.default_int_handler)


def test_ctrl_c_interrupts_a_long_simulation():
    """The paper disc at λ = 1.25 on a 1 mm mesh takes minutes (it is solved again with
    self-contact); SIGINT 1 s in stops it at the next continuation step."""
    _interrupt_with_keyboard_interrupt()
    timer = threading.Timer(1.0, lambda: os.kill(os.getpid(), signal.SIGINT))
    start = time.monotonic()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        kiri.simulate(PAPER, lambda_=1.25, edge_mm=1.0)
    elapsed = time.monotonic() - start
    assert elapsed < 30.0, elapsed
    # The package still works after the interruption.
    assert kiri.simulate(PAPER, lambda_=1.05, edge_mm=3.0).summary["converged"] is True


def test_ctrl_c_interrupts_a_branch_study():
    """Branches of the paper disc on a 1 mm mesh from 1.0 to 1.3 take minutes; SIGINT 1 s in
    stops the study at its next point or continuation step."""
    _interrupt_with_keyboard_interrupt()
    timer = threading.Timer(1.0, lambda: os.kill(os.getpid(), signal.SIGINT))
    start = time.monotonic()
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        kiri.branches(PAPER, 1.0, 1.3, edge_mm=1.0)
    elapsed = time.monotonic() - start
    assert elapsed < 30.0, elapsed


def test_a_mesh_too_large_for_the_machine_is_refused_with_the_cli_message(cli, tmp_path):
    """0.01 mm edges on the 20 mm disc: about 3·10⁷ faces and 300 GB, refused before any
    work (the machine has 24 GB)."""
    cli_msg = cli_error(
        cli, "simulate", "--design", str(PAPER), "--edge-mm", "0.01",
        "--out", str(tmp_path), expect=2,
    )  # fmt: skip
    with pytest.raises(ValueError) as e:
        kiri.simulate(PAPER, edge_mm=0.01)
    assert str(e.value).startswith("mesh too large for this machine: edge 0.01 mm gives about")
    # The same numbers but the available memory, which moves between the two runs.
    same = lambda m: m.split(" GB of memory available")[0].rsplit(" ", 1)[0]
    assert same(str(e.value)) == same(cli_msg)
    with pytest.raises(ValueError, match="mesh too large"):
        kiri.critical(PAPER, edge_mm=0.01)
