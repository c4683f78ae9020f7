//! The design space: the continuous variables of one cut count n_c, their bounds, the
//! manufacturability constraints, and the design file a point stands for.

use std::f64::consts::PI;

use kiri_shell::design::{
    BilayerDesign, Design, Layers, MaterialLaw, MeshSpec, Pattern, PrestrainLaw, SolverSpec,
};

use crate::morph::Geometry;

/// Number of continuous design variables: `(dθ, r̄, λ, R)`.
pub const N_VARS: usize = 4;

/// Names of the variables, in order, with their units.
pub const VAR_NAMES: [&str; N_VARS] = ["gap_rad", "inner_ratio", "lambda", "radius_mm"];

/// A point of the design space for one n_c: `[dθ (rad), r̄, λ, R (mm)]`.
pub type Vars = [f64; N_VARS];

/// What a design must satisfy besides reaching the target.
#[derive(Clone, Debug)]
pub struct Space {
    /// Number of gaps of this search.
    pub n_c: usize,
    /// Lower bounds of `[dθ, r̄, λ, R]`.
    pub lower: Vars,
    /// Upper bounds of `[dθ, r̄, λ, R]`.
    pub upper: Vars,
    /// Narrowest gap a cutter can hold: `r̄·R·dθ ≥ min_gap_mm` (mm).
    pub min_gap_mm: f64,
    /// Narrowest petal a cutter can hold: `r̄·R·(2π/n_c − dθ) ≥ min_petal_mm` (mm).
    pub min_petal_mm: f64,
    /// The layers (preset name or explicit).
    pub layers: Layers,
    /// Layer material law of the model.
    pub material_law: MaterialLaw,
    /// Mesh edge of the design evaluations (mm).
    pub edge_mm: f64,
}

/// A linear(ized) inequality `value + gradᵀ·(p − p₀) ≥ 0` in the variables p.
#[derive(Clone, Debug)]
pub struct Inequality {
    /// What it says, for reports (e.g. `"gap ≥ 0.5 mm"`).
    pub name: String,
    /// Value at p₀ (≥ 0 when satisfied), in the constraint's own unit.
    pub value: f64,
    /// Gradient with respect to `[dθ, r̄, λ, R]`.
    pub grad: Vars,
}

impl Space {
    /// The geometry part of a point.
    pub fn geometry(p: &Vars) -> Geometry {
        Geometry {
            gap_rad: p[0],
            inner_ratio: p[1],
            radius_mm: p[3],
        }
    }

    /// The design file of point `p`, meshed at `edge_mm`.
    pub fn design(&self, p: &Vars, edge_mm: f64) -> Design {
        Design::Bilayer(BilayerDesign {
            radius_mm: p[3],
            layers: self.layers.clone(),
            pattern: Pattern {
                n_c: self.n_c,
                gap_rad: Some(p[0]),
                alpha: None,
                inner_ratio: p[1],
                phase_rad: 0.0,
            },
            lambda: p[2],
            prestrain_law: PrestrainLaw::Exact,
            material_law: self.material_law,
            mesh: MeshSpec { edge_mm },
            solver: SolverSpec::default(),
            result: None,
        })
    }

    /// The manufacturability constraints at `p` (exact values, exact gradients).
    pub fn manufacturing(&self, p: &Vars) -> Vec<Inequality> {
        let [dt, rb, _, r] = *p;
        let sector = 2.0 * PI / self.n_c as f64;
        vec![
            Inequality {
                name: format!("narrowest gap r̄·R·dθ ≥ {} mm", self.min_gap_mm),
                value: rb * r * dt - self.min_gap_mm,
                grad: [rb * r, r * dt, 0.0, rb * dt],
            },
            Inequality {
                name: format!(
                    "narrowest petal r̄·R·(2π/n_c − dθ) ≥ {} mm",
                    self.min_petal_mm
                ),
                value: rb * r * (sector - dt) - self.min_petal_mm,
                grad: [-rb * r, r * (sector - dt), 0.0, rb * (sector - dt)],
            },
        ]
    }

    /// Largest violation of the manufacturability constraints and bounds at `p` (mm for the
    /// constraints, the variables' units for the bounds; 0 when all hold).
    pub fn violation(&self, p: &Vars) -> f64 {
        let mut v = self
            .manufacturing(p)
            .iter()
            .map(|c| (-c.value).max(0.0))
            .fold(0.0, f64::max);
        for i in 0..N_VARS {
            v = v.max(self.lower[i] - p[i]).max(p[i] - self.upper[i]);
        }
        v
    }

    /// `p` moved into the bounds.
    pub fn clamp(&self, p: &Vars) -> Vars {
        std::array::from_fn(|i| p[i].clamp(self.lower[i], self.upper[i]))
    }

    /// Removed area fraction α = n_c·dθ·(1 − r̄²)/(2π) at `p`.
    pub fn alpha(&self, p: &Vars) -> f64 {
        self.n_c as f64 * p[0] * (1.0 - p[1] * p[1]) / (2.0 * PI)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn space() -> Space {
        Space {
            n_c: 10,
            lower: [0.01, 0.1, 1.0, 10.0],
            upper: [0.5, 0.8, 1.4, 30.0],
            min_gap_mm: 0.5,
            min_petal_mm: 1.0,
            layers: Layers::Preset("paper-vhb".into()),
            material_law: MaterialLaw::NeoHookean,
            edge_mm: 1.5,
        }
    }

    #[test]
    fn manufacturing_gradients_match_finite_differences() {
        let s = space();
        let p = [0.1, 0.4, 1.2, 20.0];
        let c0 = s.manufacturing(&p);
        for i in 0..N_VARS {
            let h = 1e-6 * p[i].abs();
            let mut q = p;
            q[i] += h;
            let mut m = p;
            m[i] -= h;
            for (k, c) in c0.iter().enumerate() {
                let fd = (s.manufacturing(&q)[k].value - s.manufacturing(&m)[k].value) / (2.0 * h);
                assert!((fd - c.grad[i]).abs() <= 1e-7 * (1.0 + fd.abs()), "{k} {i}");
            }
        }
        // The paper's disc: gap 0.8 mm, petal 0.4·20·(0.628 − 0.1) = 4.23 mm.
        assert!((c0[0].value - 0.3).abs() < 1e-12);
        assert!((c0[1].value - (8.0 * (0.2 * PI - 0.1) - 1.0)).abs() < 1e-12);
        assert!((s.alpha(&p) - 0.13369).abs() < 1e-5);
    }
}
