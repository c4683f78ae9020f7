"""Type stubs of ``kiri._native``, the compiled module (crates/kiri-py/src/lib.rs).

Use the public API in ``kiri`` (``kiri.simulate`` and the rest); these functions take the
design as text plus ``is_path`` and hand arrays back as native-endian bytes.
"""

from typing import Any, Dict, List, Optional, Tuple

class SolveError(RuntimeError):
    """A solve that gave no result; ``diagnostics`` holds what the command would write."""

    diagnostics: Dict[str, Any]
    result: Any

class Simulated:
    """A converged simulation (wrapped by ``kiri.Result``)."""

    def summary_json(self) -> str:
        """``summary.json`` as the command line writes it (JSON text)."""
    def invalid(self) -> Optional[str]:
        """Why the converged state is not physical, or None."""
    def vertices(self) -> bytes:
        """Canonical-frame positions, float64, 3 per vertex."""
    def displacements(self) -> bytes:
        """Rigid-motion-free displacements, float64, 3 per vertex."""
    def reference_vertices(self) -> bytes:
        """Flat reference positions, float64, 2 per vertex."""
    def faces(self) -> bytes:
        """Triangles, int64, 3 per face."""
    def coverage(self) -> bytes:
        """Per-face top-layer coverage, float64."""
    def save(self, dir: str) -> None:
        """Writes shape.obj, shape.vtk and summary.json into ``dir``."""

class Designed:
    """A finished design search (wrapped by ``kiri.DesignResult``)."""

    def design_json(self) -> str:
        """``design.json`` as the command line writes it (JSON text)."""
    def verdict(self) -> Optional[Tuple[int, str]]:
        """None on success, else (exit status, the command line's message)."""
    def shape_vertices(self) -> Optional[bytes]:
        """The fine shape placed on the target, float64, 3 per vertex."""
    def shape_faces(self) -> Optional[bytes]:
        """Its triangles, int64, 3 per face."""
    def distances(self) -> Optional[bytes]:
        """Per-vertex distance to the target (mm), float64."""
    def save(self, dir: str) -> None:
        """Writes the files of ``kiri-design design`` into ``dir``."""

def simulate(
    design: str,
    is_path: bool,
    lambda_: Optional[float] = None,
    kappa0: Optional[float] = None,
    edge_mm: Optional[float] = None,
    material_law: Optional[str] = None,
    tol: Optional[float] = None,
    contact: bool = False,
    no_contact: bool = False,
    target: Optional[str] = None,
    threads: int = 1,
    allow_large_mesh: bool = False,
) -> Simulated:
    """``kiri-design simulate`` (see ``kiri.simulate``)."""

def design(
    target_path: Optional[str],
    vertices: Optional[bytes],
    faces: Optional[bytes],
    options: Dict[str, Any],
) -> Designed:
    """``kiri-design design`` (see ``kiri.design``)."""

def critical(
    design: str,
    is_path: bool,
    param: Optional[str] = None,
    edge_mm: Optional[float] = None,
    step: Optional[float] = None,
    max: Optional[float] = None,
    allow_large_mesh: bool = False,
) -> str:
    """``kiri-design critical``: its JSON (see ``kiri.critical``)."""

def branches(
    design: str,
    is_path: bool,
    from_: float,
    to: float,
    intervals: int = 12,
    at: List[float] = ...,
    modes: List[int] = ...,
    edge_mm: Optional[float] = None,
    allow_large_mesh: bool = False,
    model: str = "full",
    contact: bool = False,
) -> str:
    """``kiri-design branches``: the report as JSON (see ``kiri.branches``)."""

def modes(
    design: str,
    is_path: bool,
    from_: float,
    to: float,
    intervals: int = 30,
    waves: List[int] = ...,
    amplitude: float = 0.05,
    edge_mm: Optional[float] = None,
    threads: Optional[int] = None,
    allow_large_mesh: bool = False,
) -> str:
    """``kiri-design modes``: ``modes.json`` as JSON (see ``kiri.modes``)."""

def study(
    out: str,
    n_c: str,
    rbar: str,
    alpha: str,
    design: Optional[str] = None,
    is_path: bool = True,
    edge_mm: Optional[float] = None,
    lambda_max: float = 1.5,
    stop_fraction: float = 0.05,
    threads: Optional[int] = None,
    shard: Optional[str] = None,
    allow_large_mesh: bool = False,
    model: str = "auto",
) -> str:
    """``kiri-design study alpha-lambda``: records and counts as JSON (see ``kiri.study``)."""

def study_kappa0(
    out: str,
    thickness_mm: Optional[str] = None,
    poisson: Optional[str] = None,
    radius_mm: Optional[str] = None,
    design: Optional[str] = None,
    is_path: bool = True,
    edge_mm: Optional[float] = None,
    model: str = "auto",
    elements: int = 32,
    max_dimensionless: float = ...,
    threads: Optional[int] = None,
    shard: Optional[str] = None,
    allow_large_mesh: bool = False,
) -> str:
    """``kiri-design study kappa0``: records and counts as JSON (see ``kiri.study_kappa0``)."""
