//! The design derivatives against finite differences of re-solved equilibria on the morphed
//! mesh, and the morphed mesh against a freshly made conforming one.

use kiri_adjoint::target_distance::TargetDistance;
use kiri_mesh::TargetSurface;
use kiri_optimize::evaluate::{EvalSettings, Evaluator, State};
use kiri_optimize::space::{Space, Vars, N_VARS};
use kiri_shell::design::{Layers, MaterialLaw};

fn space(edge_mm: f64) -> Space {
    Space {
        n_c: 8,
        lower: [0.01, 0.1, 1.001, 14.0],
        upper: [0.6, 0.8, 1.4, 26.0],
        min_gap_mm: 0.5,
        min_petal_mm: 1.0,
        layers: Layers::Preset("paper-vhb".into()),
        material_law: MaterialLaw::NeoHookean,
        edge_mm,
    }
}

fn tight() -> EvalSettings {
    let mut s = EvalSettings::default();
    s.newton.rel_tol = 1e-13;
    s.newton.max_iterations = 100;
    s
}

const P0: Vars = [0.15, 0.4, 1.08, 20.0];

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / a.abs().max(b.abs()).max(1e-300)
}

/// `dx*/dp`, `dD/dp` and `dμ/dp` for all four variables against central differences of
/// equilibria re-solved (warm, to 1e-13) at `p ± h e_i` on the same morphed mesh.
#[test]
fn derivatives_match_finite_differences_of_the_morphed_mesh() {
    let target = TargetDistance::new(TargetSurface::hemisphere(12.73, 16)).unwrap();
    let mut eval = Evaluator::new(space(3.0), &P0, &target, tight()).unwrap();
    let s0 = eval.evaluate(&P0, None).unwrap();
    assert!(s0.inertia.negative == 0, "start not stable");
    let d = eval.derivatives(&s0).unwrap();
    let r0 = &s0.fit.residuals;
    for i in 0..N_VARS {
        let h = 1e-4 * P0[i];
        let at = |eval: &mut Evaluator, t: f64| -> State {
            let mut p = P0;
            p[i] += t;
            eval.evaluate(&p, Some(&s0)).unwrap()
        };
        let (sp, sm) = (at(&mut eval, h), at(&mut eval, -h));
        assert!(
            !sp.from_flat && !sm.from_flat,
            "variable {i} left the branch"
        );
        // Equilibrium derivative (positions and director angles).
        let fd: Vec<f64> =
            sp.x.iter()
                .zip(&sm.x)
                .map(|(a, b)| (a - b) / (2.0 * h))
                .collect();
        let err = fd
            .iter()
            .zip(&d.dx[i])
            .map(|(a, b)| (a - b).powi(2))
            .sum::<f64>()
            .sqrt();
        let norm = fd.iter().map(|a| a * a).sum::<f64>().sqrt();
        assert!(
            err <= 1e-6 * norm,
            "dx/dp[{i}]: |error| {err:e} vs |dx| {norm:e}"
        );
        // Objective gradient (Gauss–Newton: Jᵀr) against D re-aligned at each point.
        let g: f64 = d.residual_jacobian[i]
            .iter()
            .zip(r0)
            .map(|(a, b)| a * b)
            .sum();
        let fd_d = (sp.fit.value() - sm.fit.value()) / (2.0 * h);
        assert!(rel(g, fd_d) < 1e-3, "dD/dp[{i}] = {g:e} vs FD {fd_d:e}");
        // Lowest eigenvalue.
        let fd_mu = (sp.eigenvalues[0] - sm.eigenvalues[0]) / (2.0 * h);
        let dmu = d.eigenvalue_gradients[0][i];
        assert!(
            (dmu - fd_mu).abs() <= 1e-4 * (fd_mu.abs() + 1e-3 * s0.eigenvalues[0] / P0[i]),
            "dμ/dp[{i}] = {dmu:e} vs FD {fd_mu:e}"
        );
    }
}

/// The morph is a discretization of the same design: a state reached by morphing the base
/// mesh to `p1` and a state on a mesh made for `p1` agree to the discretization error.
#[test]
fn morphed_mesh_agrees_with_a_fresh_conforming_mesh() {
    let target = TargetDistance::new(TargetSurface::hemisphere(12.73, 16)).unwrap();
    let p1: Vars = [0.2, 0.33, 1.08, 18.0];
    let mut morphed = Evaluator::new(space(2.0), &P0, &target, EvalSettings::default()).unwrap();
    let mut fresh = Evaluator::new(space(2.0), &p1, &target, EvalSettings::default()).unwrap();
    let a = morphed.evaluate(&p1, None).unwrap();
    let b = fresh.evaluate(&p1, None).unwrap();
    assert!(
        rel(a.energy, b.energy) < 0.02,
        "{} vs {}",
        a.energy,
        b.energy
    );
    assert!(
        rel(a.height_mm, b.height_mm) < 0.02,
        "{} vs {}",
        a.height_mm,
        b.height_mm
    );
    assert_eq!(a.mode_k, b.mode_k);
}
