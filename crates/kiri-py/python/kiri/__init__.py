"""kiri: inverse design of soft kirigami bilayer discs, from Python.

The solver, the designer and the stability studies of ``kiri-design`` (the Rust workspace
this package is built from), called in-process: the same library functions as the command
line, so the same design gives the same numbers bit for bit.

Units everywhere: mm, kPa, rad; energies in kPa·mm³ (µJ).

Functions:

- :func:`simulate` — the equilibrium shape of a design (``kiri-design simulate``);
- :func:`design` — a design for a target surface (``kiri-design design``);
- :func:`critical` — where the symmetric branch loses stability (``kiri-design critical``);
- :func:`branches` — equilibrium branches between two loads (``kiri-design branches``);
- :func:`study` — the α–λ map, resumable (``kiri-design study alpha-lambda``).

Errors: bad input raises :class:`ValueError` with the command line's message; a solve
that gives no result raises :class:`SolveError` (a :class:`RuntimeError`) carrying
``diagnostics``. Long calls release the GIL. Ctrl-C (``KeyboardInterrupt``) stops
:func:`simulate` after the current continuation step, :func:`design` after the current
SQP trial or screening solve, :func:`critical` and :func:`branches` after the current sample
or branch point, and :func:`study` after the points being solved.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from . import _native
from ._native import SolveError

__all__ = [
    "simulate",
    "design",
    "critical",
    "branches",
    "study",
    "study_kappa0",
    "modes",
    "Result",
    "DesignResult",
    "SolveError",
]

__version__ = "0.1.0"

#: A design: a path to a design file (JSON, docs/formats.md) or the same content as a dict.
DesignLike = Union[str, "os.PathLike[str]", Dict[str, Any]]


def _design_arg(design: DesignLike) -> Tuple[str, bool]:
    """The design as (text, is_path) for the native module."""
    if isinstance(design, dict):
        return json.dumps(design), False
    if isinstance(design, (str, os.PathLike)):
        return os.fspath(design), True
    raise TypeError(f"design must be a path or a dict (got {type(design).__name__})")


def _f64(data: bytes, columns: int) -> np.ndarray:
    """A float64 array of `columns` columns viewing native bytes (copied, writable)."""
    a = np.frombuffer(data, dtype=np.float64).copy()
    return a.reshape(-1, columns) if columns > 1 else a


def _i64(data: bytes) -> np.ndarray:
    """An (n, 3) int64 array of triangles from native bytes (copied, writable)."""
    return np.frombuffer(data, dtype=np.int64).copy().reshape(-1, 3)


class Result:
    """A converged equilibrium of :func:`simulate`.

    Attributes:
        vertices: (n, 3) float64, vertex positions in the canonical frame (mm): centre of
            mass at the origin, rim plane horizontal, apex up (what ``shape.obj`` holds).
        faces: (m, 3) int64, triangles as 0-based vertex indices.
        displacements: (n, 3) float64, displacement with the rigid motion removed (mm).
        reference_vertices: (n, 2) float64, the flat disc's vertices (mm).
        coverage: (m,) float64, per-face coverage of the cut (top) layer: 1 on it, 0 in a gap.
        summary: dict, ``summary.json`` exactly as ``kiri-design simulate`` writes it.
        stable: bool, no negative eigenvalue of the rigid-mode-free Hessian.
        energy: float, elastic energy (kPa·mm³).
    """

    def __init__(self, native: "_native.Simulated") -> None:
        """Wraps the native result (made by :func:`simulate`)."""
        self._native = native
        self.vertices: np.ndarray = _f64(native.vertices(), 3)
        self.faces: np.ndarray = _i64(native.faces())
        self.displacements: np.ndarray = _f64(native.displacements(), 3)
        self.reference_vertices: np.ndarray = _f64(native.reference_vertices(), 2)
        self.coverage: np.ndarray = _f64(native.coverage(), 1)
        self.summary: Dict[str, Any] = json.loads(native.summary_json())

    @property
    def stable(self) -> bool:
        """No negative eigenvalue of the rigid-mode-free Hessian (``summary["stable"]``)."""
        return bool(self.summary["stable"])

    @property
    def energy(self) -> float:
        """Elastic energy in kPa·mm³ (``summary["energy"]``)."""
        return float(self.summary["energy"])

    @property
    def height_mm(self) -> Optional[float]:
        """Centre height over the rim's best-fit plane in mm (``summary["height_mm"]``)."""
        return self.summary.get("height_mm")

    def save(self, directory: Union[str, "os.PathLike[str]"]) -> Path:
        """Writes ``shape.obj``, ``shape.vtk`` and ``summary.json`` into ``directory``
        (created if needed), as ``kiri-design simulate --out`` does; returns its path."""
        path = Path(directory)
        self._native.save(os.fspath(path))
        return path

    def __repr__(self) -> str:
        """A one-line description: faces, load, height, stability."""
        s = self.summary
        return (
            f"<kiri.Result {s['faces']} faces, {s['param_name']} = {s['param']}, "
            f"H = {s.get('height_mm')} mm, stable = {s['stable']}>"
        )


def simulate(
    design: DesignLike,
    *,
    lambda_: Optional[float] = None,
    kappa0: Optional[float] = None,
    edge_mm: Optional[float] = None,
    material_law: Optional[str] = None,
    tol: Optional[float] = None,
    contact: bool = False,
    no_contact: bool = False,
    target: Optional[Union[str, "os.PathLike[str]"]] = None,
    threads: int = 1,
    allow_large_mesh: bool = False,
) -> Result:
    """The equilibrium shape of a design, as ``kiri-design simulate`` computes it.

    Starts flat and stress-free and follows the equilibrium by continuation to the design's
    load. The keyword overrides are the command's options (``lambda_`` is ``--lambda``).

    Args:
        design: a design file path, or the design as a dict (docs/formats.md).
        lambda_: prestretch λ of a bilayer design.
        kappa0: natural curvature κ0 (1/mm) of a uniform design.
        edge_mm: target mesh edge length (mm).
        material_law: ``"neo_hookean"`` or ``"stvk"``.
        tol: relative Newton tolerance, in (0, 1).
        contact: self-contact from the start.
        no_contact: no self-contact, not even the automatic re-solve.
        target: a target surface (OBJ): adds ``summary["target_distance"]``.
        threads: assembly threads (results are identical for any count).
        allow_large_mesh: run even when the mesh is estimated to need more than 80% of the
            machine's available memory (refused with ValueError otherwise).

    Returns:
        A :class:`Result`.

    Raises:
        ValueError: bad input (the command's message; its exit status 2).
        SolveError: the solve failed (``diagnostics`` is the failed ``summary.json``), or the
            state is not physical (``diagnostics`` is the summary, ``result`` the
            :class:`Result` for inspection).
        KeyboardInterrupt: Ctrl-C, after the current continuation step.
    """
    text, is_path = _design_arg(design)
    native = _native.simulate(
        text,
        is_path,
        lambda_=lambda_,
        kappa0=kappa0,
        edge_mm=edge_mm,
        material_law=material_law,
        tol=tol,
        contact=contact,
        no_contact=no_contact,
        target=None if target is None else os.fspath(target),
        threads=threads,
        allow_large_mesh=allow_large_mesh,
    )
    result = Result(native)
    why = native.invalid()
    if why is not None:
        err = SolveError(why)
        err.diagnostics = result.summary
        err.result = result
        raise err
    return result


class DesignResult:
    """The outcome of :func:`design`.

    Attributes:
        design: dict, ``design.json`` exactly as ``kiri-design design`` writes it: the
            winning design (a design :func:`simulate` accepts) with its ``result`` block.
        reached: bool, the fine-mesh RMS distance is within the tolerance.
        message: None on success, else what the command line says (and its exit status in
            ``status``: 3 when the best design is farther than the tolerance).
        shape: ((n, 3) float64, (m, 3) int64) or None, the fine equilibrium placed onto
            the target (``shape.obj``).
        distances: (n,) float64 or None, each shape vertex's distance to the target (mm).
    """

    def __init__(self, native: "_native.Designed") -> None:
        """Wraps the native result (made by :func:`design`)."""
        self._native = native
        self.design: Dict[str, Any] = json.loads(native.design_json())
        verdict = native.verdict()
        self.status: int = 0 if verdict is None else verdict[0]
        self.message: Optional[str] = None if verdict is None else verdict[1]
        self.reached: bool = bool(self.design["result"].get("reached", False))
        v, f, d = native.shape_vertices(), native.shape_faces(), native.distances()
        self.shape: Optional[Tuple[np.ndarray, np.ndarray]] = (
            None if v is None or f is None else (_f64(v, 3), _i64(f))
        )
        self.distances: Optional[np.ndarray] = None if d is None else _f64(d, 1)

    @property
    def result(self) -> Dict[str, Any]:
        """The ``result`` block of ``design.json``: distances, stability, every cut count."""
        return self.design["result"]

    def save(self, directory: Union[str, "os.PathLike[str]"]) -> Path:
        """Writes the files ``kiri-design design --out`` writes (design.json, cuts.svg,
        cuts.dxf, shape.obj, shape.vtk, history.csv, report.md and its PNG pictures) into
        ``directory``, created if needed; an earlier run's files there are removed first.
        Returns its path."""
        path = Path(directory)
        self._native.save(os.fspath(path))
        return path

    def __repr__(self) -> str:
        """A one-line description: the winning pattern and its distance."""
        r = self.result
        if "n_c" not in r:
            return "<kiri.DesignResult: no feasible design>"
        rms = (r.get("verified") or {}).get("distances", {}).get("rms_mm")
        return (
            f"<kiri.DesignResult n_c = {r['n_c']}, λ = {r['lambda']:.4f}, "
            f"R = {r['radius_mm']:.2f} mm, fine RMS = {rms} mm, reached = {self.reached}>"
        )


TargetLike = Union[str, "os.PathLike[str]", Tuple[Any, Any]]


def design(target: TargetLike, **options: Any) -> DesignResult:
    """A kirigami design whose released shape matches a target surface, as
    ``kiri-design design --target`` finds it (same search, same result).

    Args:
        target: an OBJ file path, or ``(vertices, faces)`` arrays ((n, 3) floats in mm,
            (m, 3) 0-based vertex indices).
        **options: the command's options by their names with ``_`` for ``-`` and their
            defaults: ``n_c`` (an int, a pair ``(first, last)`` or ``"A:B"``; 4:24),
            ``lambda_max`` (1.4), ``radius_mm`` (None: free), ``layers`` (a preset name,
            a JSON file path or a dict; "paper-vhb"), ``min_gap_mm`` (0.5),
            ``min_petal_mm`` (1.0), ``edge_mm`` (1.6), ``verify_edge_mm`` (0.62),
            ``screen_edge_mm`` (3.2), ``polish`` (6), ``first_round`` (5), ``finalists``
            (2), ``starts`` (1), ``max_iterations`` (30), ``contact`` ("auto", "on" or
            "off"; "auto"), ``tolerance_pct`` (5.0), ``threads`` (2; results are
            identical for any count).

    Returns:
        A :class:`DesignResult` (also when the best design is farther than the tolerance:
        then ``reached`` is False and ``message`` says what binds).

    Raises:
        ValueError: bad input (the command's message).
        TypeError: an unknown option.
        SolveError: no cut count gave a stable, intersection-free state (``diagnostics`` is
            design.json's ``result``, ``result`` the :class:`DesignResult`).
        KeyboardInterrupt: Ctrl-C, after the current SQP trial or screening solve.
    """
    if isinstance(target, (str, os.PathLike)):
        native = _native.design(os.fspath(target), None, None, options)
    elif isinstance(target, (tuple, list)) and len(target) == 2:
        v = np.ascontiguousarray(target[0], dtype=np.float64)
        f = np.asarray(target[1])
        if v.ndim != 2 or v.shape[1] != 3 or f.ndim != 2 or f.shape[1] != 3:
            raise ValueError(
                f"target (vertices, faces) must be (n, 3) and (m, 3) arrays "
                f"(got {v.shape} and {f.shape})"
            )
        if not np.issubdtype(f.dtype, np.integer):
            raise ValueError(f"target faces must be integers (got {f.dtype})")
        f = np.ascontiguousarray(f, dtype=np.int64)
        native = _native.design(None, v.tobytes(), f.tobytes(), options)
    else:
        raise TypeError("target must be an OBJ path or a (vertices, faces) pair")
    result = DesignResult(native)
    if result.status == 1:
        err = SolveError(result.message)
        err.diagnostics = result.result
        err.result = result
        raise err
    return result


def critical(
    design: DesignLike,
    *,
    param: Optional[str] = None,
    edge_mm: Optional[float] = None,
    step: Optional[float] = None,
    max: Optional[float] = None,
    allow_large_mesh: bool = False,
) -> Dict[str, Any]:
    """Where the symmetric branch first loses stability, as ``kiri-design critical``.

    Follows the stable branch from the stress-free state and extrapolates the lowest
    eigenvalue of the rigid-mode-free Hessian to zero.

    Args:
        design: a design file path or dict.
        param: ``"lambda"`` (bilayer) or ``"kappa0"`` (uniform); by default the design's.
        edge_mm: mesh edge length override (mm).
        step: first march step (default 0.02 in λ, 0.4·h/R² in κ0).
        max: search no further than this load.
        allow_large_mesh: run a mesh estimated to exceed 80% of the available memory.

    Returns:
        The command's JSON as a dict: ``param``, ``critical``, ``critical_dimensionless``
        (uniform only), ``mode_k``, ``last_change``, ``samples``, ``wall_s``, ``faces``,
        ``model`` (``"full"``: the full disc, as the CLI's default ``--model full``).

    Raises:
        ValueError: bad input.
        SolveError: a solve failed or no loss of stability was found in range.
        KeyboardInterrupt: Ctrl-C, after the current sample.
    """
    text, is_path = _design_arg(design)
    return json.loads(
        _native.critical(
            text,
            is_path,
            param=param,
            edge_mm=edge_mm,
            step=step,
            max=max,
            allow_large_mesh=allow_large_mesh,
        )
    )


def branches(
    design: DesignLike,
    from_: float,
    to: float,
    *,
    intervals: int = 12,
    at: Sequence[float] = (),
    modes: Sequence[int] = (2, 3, 4, 5),
    edge_mm: Optional[float] = None,
    allow_large_mesh: bool = False,
    model: str = "full",
    contact: bool = False,
) -> Dict[str, Any]:
    """Every equilibrium branch between two loads, as ``kiri-design branches``.

    Args:
        design: a design file path or dict.
        from_: first load value (λ or κ0).
        to: last load value.
        intervals: grid intervals between them.
        at: grid values at which to multi-start (default: ``to``).
        modes: rim wavenumbers of the multi-start perturbations.
        edge_mm: mesh edge length override (mm).
        allow_large_mesh: run a mesh estimated to exceed 80% of the available memory.
        model: ``"full"`` or ``"sector"``: the model that follows the n_c-fold symmetric
            branch (``--model``; sector: over the whole range, every branch on the cyclic
            mesh; kirigami discs with n_c ≥ 3).
        contact: solve every full-disc state with the self-contact barrier (``--contact``;
            also on when the design's ``solver.contact.enabled`` is).

    Returns:
        A dict: ``points`` (one dict per equilibrium: branch, param, energy, height_mm,
        mode_k, stable, min_eigenvalue, self_intersections — the rows of ``branches.csv`` at full precision),
        and ``critical.json``'s ``param``, ``bifurcations``, ``energy_crossings``,
        ``branch_ends``, ``branches`` (origins), ``faces``, ``contact``, ``symmetric_model``, ``wall_s``.

    Raises:
        ValueError: bad input.
        SolveError: the primary branch could not be followed.
        KeyboardInterrupt: Ctrl-C, after the current branch point or continuation step.
    """
    text, is_path = _design_arg(design)
    return json.loads(
        _native.branches(
            text,
            is_path,
            float(from_),
            float(to),
            intervals=intervals,
            at=[float(a) for a in at],
            modes=[int(m) for m in modes],
            edge_mm=edge_mm,
            allow_large_mesh=allow_large_mesh,
            model=model,
            contact=contact,
        )
    )


def modes(
    design: DesignLike,
    from_: float,
    to: float,
    *,
    intervals: int = 30,
    waves: Sequence[int] = (3, 4, 5),
    amplitude: float = 0.05,
    edge_mm: Optional[float] = None,
    threads: Optional[int] = None,
    allow_large_mesh: bool = False,
) -> Dict[str, Any]:
    """The rim-wave states of an uncut disc and the lowest stable one per load, as
    ``kiri-design modes`` (the paper's mode sequence k = 0, 2, 3, 4).

    Args:
        design: an uncut bilayer disc (n_c = 0) or a uniform disc: a path or dict.
        from_: first load value (λ or κ0).
        to: last load value.
        intervals: grid intervals between them.
        waves: wavenumbers k ≥ 3 of the sector models, one cyclic mesh each (k = 2 states
            are always computed, on the whole disc of each mesh).
        amplitude: rim-wave amplitude of the starts, as a fraction of R.
        edge_mm: mesh edge length override (mm).
        threads: worker threads (default: all cores); the result is the same for any count.
        allow_large_mesh: run a mesh estimated to exceed 80% of the available memory.

    Returns:
        ``modes.json``'s content: ``points`` (one dict per state: mesh_sectors, state,
        start, model, param, energy, delta_energy, height_mm, mode_k, stable, negative,
        full_negative, unstable_harmonics, self_intersections), ``lowest`` (param, state,
        delta_energy, stable_states per grid load), ``meshes``, ``notes``, ``param``,
        ``wall_s``.

    Raises:
        ValueError: bad input (a kirigami design, k < 3, an amplitude outside (0, 1), …).
        SolveError: a sector model could not be set up.
        KeyboardInterrupt: Ctrl-C, after the state being classified.
    """
    text, is_path = _design_arg(design)
    return json.loads(
        _native.modes(
            text,
            is_path,
            float(from_),
            float(to),
            intervals=intervals,
            waves=[int(k) for k in waves],
            amplitude=float(amplitude),
            edge_mm=edge_mm,
            threads=threads,
            allow_large_mesh=allow_large_mesh,
        )
    )


def _axis(values: Union[str, float, int, Sequence[Union[float, int]]]) -> str:
    """A study axis as the command line's text (a list joined by commas, each float in its
    shortest exact form)."""
    if isinstance(values, str):
        return values
    if isinstance(values, (int, float)):
        values = [values]
    return ",".join(repr(v) if isinstance(v, int) else repr(float(v)) for v in values)


def study(
    out: Union[str, "os.PathLike[str]"],
    *,
    alpha: Union[str, float, Sequence[float]],
    n_c: Union[str, int, Sequence[int]] = 10,
    rbar: Union[str, float, Sequence[float]] = 0.4,
    design: Optional[DesignLike] = None,
    edge_mm: Optional[float] = None,
    lambda_max: float = 1.5,
    stop_fraction: float = 0.05,
    threads: Optional[int] = None,
    shard: Optional[str] = None,
    allow_large_mesh: bool = False,
    model: str = "auto",
) -> Dict[str, Any]:
    """The α–λ map, as ``kiri-design study alpha-lambda``: for every n_c × r̄ × α, where the
    n_c-fold symmetric state first loses stability (λ_bif) and its mode k.

    Resumable: points finished in ``out`` (``points.jsonl``) are skipped; writes
    ``study.json``, ``points.jsonl``, ``map.csv``, ``map.svg``, ``map.png`` there.

    Args:
        out: the study directory.
        alpha: removed fractions α: ``"start:end:count"``, a value or a list.
        n_c: gap counts: an int, a list or ``"8:12"``.
        rbar: inner radius ratios r̄: a value, a list or ``"a:b:n"``.
        design: the disc (a bilayer design path or dict); default the paper's.
        edge_mm: mesh edge (mm); default the design's, else 1.5.
        lambda_max: top of the λ search.
        stop_fraction: stop approaching λ_bif below this fraction of the first eigenvalue.
        threads: worker threads (default all cores).
        shard: ``"i/N"``: run every N-th point only.
        allow_large_mesh: run even when the finest point's mesh is estimated to exceed 80%
            of the available memory.
        model: ``"auto"`` (the sector model for n_c ≥ 3, the full disc for n_c = 2),
            ``"sector"`` or ``"full"``; each record's ``model`` says which ran.

    Returns:
        ``{"records": [...], "solved": int, "skipped": int, "wall_s": float}``: the records
        are map.csv's rows (n_c, rbar, alpha, dtheta, lambda_bif, mode_k, ...).

    Raises:
        ValueError: bad input, or ``out`` holds a study with other settings.
        OSError: the directory cannot be written.
        KeyboardInterrupt: Ctrl-C, after the points being solved finish (finished points
            are kept: a rerun resumes).
    """
    text, is_path = (None, True) if design is None else _design_arg(design)
    return json.loads(
        _native.study(
            os.fspath(out),
            _axis(n_c),
            _axis(rbar),
            _axis(alpha),
            design=text,
            is_path=is_path,
            edge_mm=edge_mm,
            lambda_max=lambda_max,
            stop_fraction=stop_fraction,
            threads=threads,
            shard=shard,
            allow_large_mesh=allow_large_mesh,
            model=model,
        )
    )


def study_kappa0(
    out: Union[str, "os.PathLike[str]"],
    *,
    thickness_mm: Optional[Union[str, float, Sequence[float]]] = None,
    poisson: Optional[Union[str, float, Sequence[float]]] = None,
    radius_mm: Optional[Union[str, float, Sequence[float]]] = None,
    design: Optional[DesignLike] = None,
    edge_mm: Optional[float] = None,
    model: str = "auto",
    elements: int = 32,
    max_dimensionless: Optional[float] = None,
    threads: Optional[int] = None,
    shard: Optional[str] = None,
    allow_large_mesh: bool = False,
) -> Dict[str, Any]:
    """κ0_crit over a grid of uncut uniform discs, as ``kiri-design study kappa0``.

    Resumable like ``study``: finished points are appended to ``out/points.jsonl`` and a
    rerun with the same settings skips them; ``map.csv``, ``map.svg`` and ``map.png`` are
    written at the end.

    Args:
        out: the study directory.
        thickness_mm, poisson, radius_mm: grids (a value, a list, or ``"start:end:count"``);
            each defaults to the base design's value.
        design: the base uniform disc (path or dict; default: targets/designs/uniform-disc.json's).
        edge_mm: mesh edge of the full model (``model="full"``).
        model: ``"auto"``/``"axisym"`` (the axisymmetric model with Fourier-harmonic
            stability) or ``"full"`` (the full disc's eigenvalue search, a check).
        elements: meridian elements of the axisymmetric model.
        max_dimensionless: search up to this κ0·R²/h (default: the command's).
        threads: worker threads (default: all cores).
        shard: ``"i/N"``: run every N-th point only (merge with ``kiri-design study merge``).
        allow_large_mesh: run a full-model mesh estimated to exceed 80% of the memory.

    Returns:
        ``{"records": [...], "solved": int, "skipped": int, "wall_s": float}``: the records
        are map.csv's rows (radius_mm, thickness_mm, poisson, kappa0_crit_per_mm,
        kappa0_crit_dimensionless, mode_k, ...).

    Raises:
        ValueError: bad input, or ``out`` holds a study with other settings.
        OSError: the directory cannot be written.
        KeyboardInterrupt: Ctrl-C, after the points being solved finish.
    """
    text, is_path = (None, True) if design is None else _design_arg(design)
    grid = lambda v: None if v is None else _axis(v)  # noqa: E731
    kwargs: Dict[str, Any] = {}
    if max_dimensionless is not None:
        kwargs["max_dimensionless"] = float(max_dimensionless)
    return json.loads(
        _native.study_kappa0(
            os.fspath(out),
            thickness_mm=grid(thickness_mm),
            poisson=grid(poisson),
            radius_mm=grid(radius_mm),
            design=text,
            is_path=is_path,
            edge_mm=edge_mm,
            model=model,
            elements=elements,
            threads=threads,
            shard=shard,
            allow_large_mesh=allow_large_mesh,
            **kwargs,
        )
    )
