//! Mesh sequencing: the equilibrium on a coarser mesh of the same design, interpolated to
//! the fine mesh, is the initial guess of the fine Newton solve. The coarse solve does the
//! large-rotation, line-searched part of the work where a Newton iteration is cheap; the
//! fine solve starts in its region of quadratic convergence.

/// Locates points of a reference plane in a triangle mesh (uniform bucket grid).
pub struct Locator<'a> {
    vertices: &'a [[f64; 2]],
    faces: &'a [[usize; 3]],
    origin: [f64; 2],
    cell: f64,
    nx: usize,
    ny: usize,
    buckets: Vec<Vec<usize>>,
}

impl<'a> Locator<'a> {
    /// Builds the grid for the mesh `(vertices, faces)` (mm).
    pub fn new(vertices: &'a [[f64; 2]], faces: &'a [[usize; 3]]) -> Locator<'a> {
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for p in vertices {
            for k in 0..2 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        let area = ((hi[0] - lo[0]) * (hi[1] - lo[1])).max(1e-300);
        let cell = (area / faces.len().max(1) as f64).sqrt() * 2.0;
        let nx = (((hi[0] - lo[0]) / cell).ceil() as usize).max(1);
        let ny = (((hi[1] - lo[1]) / cell).ceil() as usize).max(1);
        let mut buckets = vec![Vec::new(); nx * ny];
        let mut loc = Locator {
            vertices,
            faces,
            origin: lo,
            cell,
            nx,
            ny,
            buckets: Vec::new(),
        };
        for (f, face) in faces.iter().enumerate() {
            let (mut a, mut b) = ([usize::MAX; 2], [0usize; 2]);
            for &v in face {
                let c = loc.cell_of(vertices[v]);
                for k in 0..2 {
                    a[k] = a[k].min(c[k]);
                    b[k] = b[k].max(c[k]);
                }
            }
            for i in a[0]..=b[0] {
                for j in a[1]..=b[1] {
                    buckets[j * nx + i].push(f);
                }
            }
        }
        loc.buckets = buckets;
        loc
    }

    fn cell_of(&self, p: [f64; 2]) -> [usize; 2] {
        let i = ((p[0] - self.origin[0]) / self.cell).floor().max(0.0) as usize;
        let j = ((p[1] - self.origin[1]) / self.cell).floor().max(0.0) as usize;
        [i.min(self.nx - 1), j.min(self.ny - 1)]
    }

    /// Barycentric coordinates of `p` in `face`.
    pub fn barycentric(&self, face: usize, p: [f64; 2]) -> [f64; 3] {
        let [a, b, c] = self.faces[face].map(|v| self.vertices[v]);
        let det = (b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1]);
        let l1 = ((p[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (p[1] - a[1])) / det;
        let l2 = ((b[0] - a[0]) * (p[1] - a[1]) - (p[0] - a[0]) * (b[1] - a[1])) / det;
        [1.0 - l1 - l2, l1, l2]
    }

    /// The face containing `p` (or, outside the mesh, the nearby face `p` is least outside
    /// of) with `p`'s barycentric coordinates in it (extrapolated if outside).
    pub fn locate(&self, p: [f64; 2]) -> (usize, [f64; 3]) {
        let c = self.cell_of(p);
        let mut best = (0usize, [1.0, 0.0, 0.0], f64::NEG_INFINITY);
        for ring in 0..=self.nx.max(self.ny) {
            let (i0, i1) = (c[0].saturating_sub(ring), (c[0] + ring).min(self.nx - 1));
            let (j0, j1) = (c[1].saturating_sub(ring), (c[1] + ring).min(self.ny - 1));
            for i in i0..=i1 {
                for j in j0..=j1 {
                    for &f in &self.buckets[j * self.nx + i] {
                        let l = self.barycentric(f, p);
                        let m = l[0].min(l[1]).min(l[2]);
                        if m > best.2 {
                            best = (f, l, m);
                        }
                    }
                }
            }
            if best.2 >= -1e-12 || (best.2 > f64::NEG_INFINITY && ring >= 1) {
                break;
            }
        }
        (best.0, best.1)
    }
}

/// Interpolates the coarse state at the fine reference vertices with curved point-normal
/// (PN) triangles: a cubic Bézier patch per coarse face from its deformed corners and
/// area-weighted vertex normals, so the guess is smooth across coarse edges instead of
/// faceted (a faceted guess would carry spurious bending energy at every coarse edge). The
/// fine director angles start at 0 (mid-edge normals along the face-normal bisectors).
/// `coarse_x` and the returned state use the DOF layout of [`crate::energy::shell::Shell`].
pub fn prolong(
    coarse_vertices: &[[f64; 2]],
    coarse_faces: &[[usize; 3]],
    coarse_x: &[f64],
    fine_vertices: &[[f64; 2]],
    fine_edges: usize,
) -> Vec<f64> {
    type V3 = nalgebra::Vector3<f64>;
    let pos = |v: usize| V3::new(coarse_x[3 * v], coarse_x[3 * v + 1], coarse_x[3 * v + 2]);
    let mut normals = vec![V3::zeros(); coarse_vertices.len()];
    for f in coarse_faces {
        let n = (pos(f[1]) - pos(f[0])).cross(&(pos(f[2]) - pos(f[0])));
        for &v in f {
            normals[v] += n;
        }
    }
    for n in &mut normals {
        let len = n.norm();
        if len > 0.0 {
            *n /= len;
        }
    }
    let loc = Locator::new(coarse_vertices, coarse_faces);
    let mut x = vec![0.0; 3 * fine_vertices.len() + fine_edges];
    for (v, p) in fine_vertices.iter().enumerate() {
        let (f, l) = loc.locate(*p);
        let c = coarse_faces[f];
        let pt = [pos(c[0]), pos(c[1]), pos(c[2])];
        let nm = [normals[c[0]], normals[c[1]], normals[c[2]]];
        // Edge control point near corner i toward corner j.
        let b =
            |i: usize, j: usize| (2.0 * pt[i] + pt[j] - (pt[j] - pt[i]).dot(&nm[i]) * nm[i]) / 3.0;
        let (b01, b10, b12, b21, b20, b02) = (b(0, 1), b(1, 0), b(1, 2), b(2, 1), b(2, 0), b(0, 2));
        let e = (b01 + b10 + b12 + b21 + b20 + b02) / 6.0;
        let centre = (pt[0] + pt[1] + pt[2]) / 3.0;
        let b111 = e + (e - centre) * 0.5;
        let [u, w1, w2] = l;
        let q = pt[0] * u.powi(3)
            + pt[1] * w1.powi(3)
            + pt[2] * w2.powi(3)
            + b01 * (3.0 * u * u * w1)
            + b10 * (3.0 * u * w1 * w1)
            + b12 * (3.0 * w1 * w1 * w2)
            + b21 * (3.0 * w1 * w2 * w2)
            + b20 * (3.0 * w2 * w2 * u)
            + b02 * (3.0 * w2 * u * u)
            + b111 * (6.0 * u * w1 * w2);
        x[3 * v..3 * v + 3].copy_from_slice(q.as_slice());
    }
    x
}

/// Relaxes the director angles of an interpolated state with every position held: one
/// Newton step on the angles alone, with a backtracking line search. [`prolong`] starts the
/// angles at 0, which leaves most of the interpolation's excess energy in the directors;
/// this removes it before the first full (and costly) Newton iteration.
///
/// The angles' Hessian is a sum of 3×3 face blocks that need no geometric derivatives
/// ([`crate::energy::shell::Shell::evaluate_directors`]), and it is spectrally like a mass
/// matrix (the bending strains are sums, not differences, of a face's angles:
/// `∂B_i/∂θ_j = 2 h_j σ_j`, `j ≠ i`), so conjugate gradients with its diagonal as
/// preconditioner solve the step in a few dozen products of the face blocks, with no
/// pattern, ordering or factorization to build. Under St Venant–Kirchhoff layers the energy
/// is quadratic in the angles and the step is exact; where the angles' Hessian is
/// indefinite (neo-Hookean layers far from equilibrium) the step is shifted until it
/// descends. Returns the energy before and after (kPa·mm³); `x` is left unchanged if no
/// shifted step descends.
pub fn relax_directors(
    shell: &crate::energy::shell::Shell,
    x: &mut [f64],
) -> Result<(f64, f64), crate::energy::shell::ShellError> {
    let nv3 = 3 * shell.n_vertices();
    let n_edges = shell.n_dofs() - nv3;
    let mut grad = vec![0.0; shell.n_dofs()];
    let mut grad_abs = vec![0.0; shell.n_dofs()];
    let mut blocks = Vec::with_capacity(shell.faces.len());
    let before =
        shell.evaluate_directors(x, &mut grad, &mut grad_abs, &mut |_, h| blocks.push(*h))?;
    let edges = &shell.face_edges;
    let mut diagonal = vec![0.0; n_edges];
    for (e, h) in edges.iter().zip(&blocks) {
        for j in 0..3 {
            diagonal[e[j]] += h[j][j];
        }
    }
    // Shift scale: |diagonal|, floored (a neo-Hookean state far from equilibrium can make
    // the angles' Hessian indefinite).
    let largest = diagonal.iter().fold(0.0f64, |m, d| m.max(d.abs()));
    let scale: Vec<f64> = diagonal
        .iter()
        .map(|d| d.abs().max(1e-12 * largest))
        .collect();
    let rhs: Vec<f64> = grad[nv3..].iter().map(|g| -g).collect();
    let mut step = vec![0.0; n_edges];
    let mut trial = x.to_vec();
    // As the Newton solver does with its factorization: unshifted first, then shifted
    // (`H + μ diag|H|`) until conjugate gradients meet no negative curvature and the step
    // descends.
    for shift in RELAX_SHIFTS {
        let outcome = crate::solve::pcg::pcg(
            &rhs,
            &mut step,
            RELAX_TOL,
            RELAX_MAX_ITERATIONS,
            |v, out| {
                for ((o, &vi), &d) in out.iter_mut().zip(v).zip(&scale) {
                    *o = shift * d * vi;
                }
                for (e, h) in edges.iter().zip(&blocks) {
                    for i in 0..3 {
                        out[e[i]] += h[i][0] * v[e[0]] + h[i][1] * v[e[1]] + h[i][2] * v[e[2]];
                    }
                }
            },
            |v| {
                v.iter_mut()
                    .zip(diagonal.iter().zip(&scale))
                    .all(|(vi, (&d, &sd))| {
                        let p = d + shift * sd;
                        *vi /= p;
                        p > 0.0
                    })
            },
        );
        if std::env::var_os("KIRI_DEBUG").is_some() {
            eprintln!("director relaxation, shift {shift:e}: conjugate gradients {outcome:?}");
        }
        if !matches!(outcome, crate::solve::pcg::PcgOutcome::Converged { .. }) {
            continue;
        }
        let slope: f64 = step.iter().zip(&rhs).map(|(p, r)| -p * r).sum();
        if !(slope < 0.0) {
            continue;
        }
        let mut alpha = 1.0;
        for _ in 0..RELAX_MAX_BACKTRACKS {
            for (t, (xi, p)) in trial[nv3..].iter_mut().zip(x[nv3..].iter().zip(&step)) {
                *t = xi + alpha * p;
            }
            if let Ok(after) = shell.energy(&trial) {
                if after <= before + 1e-4 * alpha * slope {
                    x.copy_from_slice(&trial);
                    return Ok((before, after));
                }
            }
            alpha *= 0.5;
        }
    }
    Ok((before, before))
}

/// Shifts `μ` (relative to the diagonal) [`relax_directors`] tries in turn.
const RELAX_SHIFTS: [f64; 8] = [0.0, 1e-4, 1e-3, 1e-2, 1e-1, 1.0, 10.0, 100.0];
/// Relative residual to which [`relax_directors`] solves its Newton step.
const RELAX_TOL: f64 = 1e-10;
/// Conjugate-gradient iterations [`relax_directors`] allows.
const RELAX_MAX_ITERATIONS: usize = 500;
/// Step halvings [`relax_directors`] allows.
const RELAX_MAX_BACKTRACKS: usize = 20;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn prolongation_reproduces_planar_affine_maps() {
        let coarse = kiri_mesh::disc_mesh(10.0, 2.0, None).unwrap().mesh;
        let fine = kiri_mesh::disc_mesh(10.0, 0.9, None).unwrap().mesh;
        // An affine map of the plane onto a plane: the PN patches are flat and exact.
        let f = |p: [f64; 2]| {
            [
                1.0 + 2.0 * p[0] - p[1],
                0.5 * p[1] + 3.0,
                p[0] - 0.25 * p[1],
            ]
        };
        let mut xc = vec![0.0; 3 * coarse.vertices.len()];
        for (v, p) in coarse.vertices.iter().enumerate() {
            xc[3 * v..3 * v + 3].copy_from_slice(&f(*p));
        }
        let xf = prolong(&coarse.vertices, &coarse.faces, &xc, &fine.vertices, 0);
        for (v, p) in fine.vertices.iter().enumerate() {
            let e = f(*p);
            for k in 0..3 {
                // Exact for affine fields, including slightly outside the coarse polygon.
                assert!((xf[3 * v + k] - e[k]).abs() < 1e-9, "{v} {k}");
            }
        }
    }

    /// On a curved state with random director angles of a cut bilayer disc (St
    /// Venant–Kirchhoff layers: the energy is quadratic in the angles), one relaxation
    /// lands on the angles' minimizer: the energy drops and the angle gradient falls below
    /// 1e-8 of its initial norm (the solve's tolerance is 1e-10), positions untouched.
    #[test]
    fn relaxation_minimizes_over_the_angles() {
        let (_, shell) = crate::solve::sparse_pattern::tests::small_cut_scene();
        let mut rng = crate::geometry::test_util::Rng::new(11);
        let nv3 = 3 * shell.n_vertices();
        let mut x = shell.flat_state();
        for v in 0..shell.n_vertices() {
            let (px, py) = (x[3 * v], x[3 * v + 1]);
            x[3 * v + 2] = 0.03 * (px * px - 0.4 * py * py);
        }
        for t in x[nv3..].iter_mut() {
            *t = rng.uniform(-0.3, 0.3);
        }
        let angle_grad = |x: &[f64]| {
            let mut g = vec![0.0; shell.n_dofs()];
            shell.evaluate(x, &mut g, None).unwrap();
            g[nv3..].iter().map(|v| v * v).sum::<f64>().sqrt()
        };
        let g0 = angle_grad(&x);
        let before = x.clone();
        let (e0, e1) = relax_directors(&shell, &mut x).unwrap();
        assert_eq!(e0, shell.energy(&before).unwrap());
        assert_eq!(e1, shell.energy(&x).unwrap());
        assert!(e1 < e0, "{e1} !< {e0}");
        assert_eq!(x[..nv3], before[..nv3], "positions held");
        let g1 = angle_grad(&x);
        assert!(g1 <= 1e-8 * g0, "angle gradient {g1:e} of {g0:e}");
    }
}
