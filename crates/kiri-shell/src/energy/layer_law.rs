//! One elastic layer of the laminate: where it sits through the thickness, its
//! St Venant–Kirchhoff moduli and how its rest metric and rest curvature relate to
//! the flat reference state.

/// A layer of the laminate, integrated exactly through its thickness.
///
/// At height `z` above the reference surface the layer's strain (a mixed tensor,
/// `ā⁻¹·(…)`) is
///
/// ```text
/// M(z) = M0 − z M1,   M0 = p·G + q·I,   M1 = p·H + r·I,
/// G = ½ ā⁻¹ (a − ā),  H = ā⁻¹ b,
/// ```
///
/// with `a`, `b` the current first and second fundamental forms and `ā` the flat
/// reference metric. The plane-stress St Venant–Kirchhoff density is
/// `W = μ tr(M²) + (λ/2) (tr M)²` (kPa), integrated over `z ∈ [z0, z1]` (mm).
///
/// Examples:
/// - unstretched layer: `p = 1, q = 0, r = 0`;
/// - layer prestretched by `λ` with rest metric `ā/λ²` (exact law): `p = λ², q = (λ² − 1)/2`;
/// - linear prestrain `S = −(λ − 1) I` (the paper's law): `p = 1, q = λ − 1`;
/// - isotropic natural curvature `κ0`, rest form `b̄ = κ0 ā`: `r = −κ0`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LayerLaw {
    /// Scale of the strain measured against the reference metric (1 = rest metric is ā).
    pub p: f64,
    /// Isotropic rest strain offset (dimensionless).
    pub q: f64,
    /// Isotropic rest curvature offset (1/mm); `−κ0` for a natural curvature κ0.
    pub r: f64,
    /// Lower face of the layer, height above the reference surface (mm).
    pub z0: f64,
    /// Upper face of the layer (mm), `z1 > z0`.
    pub z1: f64,
    /// Shear modulus μ = E / (2(1 + ν)) (kPa).
    pub mu: f64,
    /// Plane-stress Lamé modulus λ = E ν / (1 − ν²) (kPa).
    pub lame: f64,
}

impl LayerLaw {
    /// A layer of Young's modulus `e_kpa`, Poisson ratio `nu` spanning `[z0, z1]` (mm),
    /// with rest-state coefficients `(p, q, r)` as in the type docs.
    pub fn new(e_kpa: f64, nu: f64, z0: f64, z1: f64, p: f64, q: f64, r: f64) -> Self {
        LayerLaw {
            p,
            q,
            r,
            z0,
            z1,
            mu: e_kpa / (2.0 * (1.0 + nu)),
            lame: e_kpa * nu / (1.0 - nu * nu),
        }
    }

    /// Thickness moments `(Z0, Z1, Z2) = ∫ (1, z, z²) dz` over the layer (mm, mm², mm³).
    pub fn moments(&self) -> (f64, f64, f64) {
        let (a, b) = (self.z0, self.z1);
        (b - a, 0.5 * (b * b - a * a), (b * b * b - a * a * a) / 3.0)
    }

    /// The (mixed) right Cauchy–Green tensor of this layer relative to its rest state at
    /// height `z` (mm), `C = I + 2(M0 − z M1)`, from the strain parts `a_part = Σ aₘ ā⁻¹Eₘ`
    /// and `b_part = Σ Bₘ ā⁻¹Eₘ` of a face (see [`strain_parts`]).
    #[inline]
    pub fn stretch(&self, a_part: &Mat2, b_part: &Mat2, z: f64) -> Mat2 {
        let c0 = 1.0 - self.p + 2.0 * self.q - 2.0 * z * self.r;
        let mut c = [[0.0; 2]; 2];
        for i in 0..2 {
            for j in 0..2 {
                c[i][j] = self.p * (a_part[i][j] - 2.0 * z * b_part[i][j]);
            }
            c[i][i] += c0;
        }
        c
    }

    /// The bilinear form `β(X, Y) = μ tr(XY) + (λ/2) tr X tr Y` on 2×2 mixed tensors.
    #[inline]
    pub fn beta(&self, x: &Mat2, y: &Mat2) -> f64 {
        let tr_xy = x[0][0] * y[0][0] + x[0][1] * y[1][0] + x[1][0] * y[0][1] + x[1][1] * y[1][1];
        let trx = x[0][0] + x[1][1];
        let try_ = y[0][0] + y[1][1];
        self.mu * tr_xy + 0.5 * self.lame * trx * try_
    }
}

/// A 2×2 matrix, row-major.
pub type Mat2 = [[f64; 2]; 2];

/// The strain parts of a face's measures `s = (a₀, a₁, a₂, B₀, B₁, B₂)`:
/// `(Σ aₘ basisₘ, Σ Bₘ basisₘ)` with `basisₘ = ā⁻¹Eₘ` the mixed edge-value basis.
#[inline]
pub fn strain_parts(basis: &[Mat2; 3], s: &[f64; 6]) -> (Mat2, Mat2) {
    let mut a_part = [[0.0; 2]; 2];
    let mut b_part = [[0.0; 2]; 2];
    for m in 0..3 {
        for i in 0..2 {
            for j in 0..2 {
                a_part[i][j] += s[m] * basis[m][i][j];
                b_part[i][j] += s[m + 3] * basis[m][i][j];
            }
        }
    }
    (a_part, b_part)
}

/// The product `a·b` of 2×2 matrices.
#[inline]
pub fn mat2_mul(a: &Mat2, b: &Mat2) -> Mat2 {
    [
        [
            a[0][0] * b[0][0] + a[0][1] * b[1][0],
            a[0][0] * b[0][1] + a[0][1] * b[1][1],
        ],
        [
            a[1][0] * b[0][0] + a[1][1] * b[1][0],
            a[1][0] * b[0][1] + a[1][1] * b[1][1],
        ],
    ]
}

/// The inverse and determinant of a 2×2 matrix with positive determinant; `None` otherwise
/// (a metric or stretch tensor that is degenerate or inverted).
#[inline]
pub fn mat2_inverse_positive(a: &Mat2) -> Option<(Mat2, f64)> {
    let det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
    if !(det > 0.0) {
        return None;
    }
    Some((
        [
            [a[1][1] / det, -a[0][1] / det],
            [-a[1][0] / det, a[0][0] / det],
        ],
        det,
    ))
}
