//! Finite-difference and invariance checks of the assembled shell energy, run for every
//! layer-law variant (bilayer exact / linear with cuts, neo-Hookean with cuts, uniform
//! natural curvature).

use crate::design::Design;
use crate::scene::Scene;

use super::midedge_face::LocalHess;
use super::shell::{Shell, NO_DOF};

/// A deterministic pseudo-random generator (xorshift), so the tests are reproducible.
pub(crate) struct Rng(u64);
impl Rng {
    pub(crate) fn new(seed: u64) -> Rng {
        Rng(seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407)
            | 1)
    }
    pub(crate) fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
}

/// The scenes checked. St Venant–Kirchhoff is set explicitly (the default is neo-Hookean)
/// on all but the `neo_hookean` scene, so that both face laws' derivatives are checked.
fn scenes() -> Vec<(Scene, f64)> {
    let bilayer: Design = serde_json::from_str(
        r#"{"kind":"bilayer","material_law":"stvk","radius_mm":6,"layers":"paper-vhb","lambda":1.2,
            "pattern":{"n_c":4,"gap_rad":0.4,"inner_ratio":0.4},"mesh":{"edge_mm":1.5}}"#,
    )
    .unwrap();
    let neo_hookean: Design = serde_json::from_str(
        r#"{"kind":"bilayer","radius_mm":6,"layers":"paper-vhb","lambda":1.2,
            "material_law":"neo_hookean",
            "pattern":{"n_c":4,"gap_rad":0.4,"inner_ratio":0.4},"mesh":{"edge_mm":1.5}}"#,
    )
    .unwrap();
    let linear: Design = serde_json::from_str(
        r#"{"kind":"bilayer","material_law":"stvk","radius_mm":6,"layers":"paper-vhb","lambda":1.2,
            "prestrain_law":"linear","mesh":{"edge_mm":1.5}}"#,
    )
    .unwrap();
    let uniform: Design = serde_json::from_str(
        r#"{"kind":"uniform","material_law":"stvk","domain":{"disc":{"radius_mm":6}},
            "layer":{"thickness_mm":0.5,"youngs_kpa":300,"poisson":0.45},"kappa0_per_mm":0.1,
            "mesh":{"edge_mm":1.5}}"#,
    )
    .unwrap();
    let strip: Design = serde_json::from_str(
        r#"{"kind":"uniform","material_law":"stvk","domain":{"strip":{"length_mm":8,"width_mm":1.5}},
            "layer":{"thickness_mm":0.2,"youngs_kpa":300,"poisson":0.3},"kappa0_per_mm":0.1,
            "mesh":{"edge_mm":0.75}}"#,
    )
    .unwrap();
    vec![
        (Scene::new(&strip).unwrap(), 0.1),
        (Scene::new(&bilayer).unwrap(), 1.2),
        (Scene::new(&linear).unwrap(), 1.2),
        (Scene::new(&neo_hookean).unwrap(), 1.2),
        (Scene::new(&uniform).unwrap(), 0.1),
    ]
}

/// A curved, perturbed state: a spherical cap plus noise, random director angles (up to
/// 0.2 rad; 0.05 rad on neo-Hookean shells, whose layers must stay uninverted through the
/// thickness: 0.2 rad over a 1.5 mm edge bends the 1.1 mm top layer past zero metric).
fn random_state(shell: &Shell, rng: &mut Rng, curvature: f64, noise: f64) -> Vec<f64> {
    let theta_amplitude = match shell.quads.first() {
        Some(super::face_law::FaceLaw::NeoHookean(_)) => 0.05,
        _ => 0.2,
    };
    let mut x = shell.flat_state();
    let nv = shell.n_vertices();
    for v in 0..nv {
        let p = shell.reference[v];
        let r2 = p[0] * p[0] + p[1] * p[1];
        x[3 * v + 2] = 0.5 * curvature * r2;
        for k in 0..3 {
            x[3 * v + k] += noise * rng.uniform();
        }
    }
    for e in 0..shell.n_edges {
        x[3 * nv + e] = theta_amplitude * rng.uniform();
    }
    x
}

fn dense_hessian(shell: &Shell, x: &[f64]) -> Vec<Vec<f64>> {
    let n = shell.n_dofs();
    let mut h = vec![vec![0.0; n]; n];
    let mut g = vec![0.0; n];
    let mut sink = |f: usize, local: &LocalHess| {
        let st = &shell.stencils[f];
        for r in 0..21 {
            for c in 0..21 {
                if st[r] != NO_DOF && st[c] != NO_DOF {
                    h[st[r]][st[c]] += local[(r, c)];
                }
            }
        }
    };
    shell.evaluate(x, &mut g, Some(&mut sink)).unwrap();
    h
}

#[test]
fn gradient_and_hessian_match_central_differences() {
    let mut rng = Rng::new(7);
    for (scene, param) in scenes() {
        let shell = scene.shell_at(param).unwrap();
        let n = shell.n_dofs();
        let x = random_state(&shell, &mut rng, 0.05, 0.05);
        let mut g = vec![0.0; n];
        shell.evaluate(&x, &mut g, None).unwrap();
        let h = dense_hessian(&shell, &x);
        let gnorm = g.iter().map(|v| v * v).sum::<f64>().sqrt();
        let eps = 1e-6;
        let mut max_g_err: f64 = 0.0;
        let mut max_h_err: f64 = 0.0;
        let mut h_scale: f64 = 0.0;
        // Check a spread of DOFs (positions and angles, interior and rim).
        for i in (0..n).step_by((n / 40).max(1)) {
            let mut xp = x.clone();
            let mut xm = x.clone();
            xp[i] += eps;
            xm[i] -= eps;
            let fd = (shell.energy(&xp).unwrap() - shell.energy(&xm).unwrap()) / (2.0 * eps);
            max_g_err = max_g_err.max((fd - g[i]).abs());
            let mut gp = vec![0.0; n];
            let mut gm = vec![0.0; n];
            shell.evaluate(&xp, &mut gp, None).unwrap();
            shell.evaluate(&xm, &mut gm, None).unwrap();
            for j in 0..n {
                let fdh = (gp[j] - gm[j]) / (2.0 * eps);
                max_h_err = max_h_err.max((fdh - h[j][i]).abs());
                h_scale = h_scale.max(h[j][i].abs());
            }
        }
        // Central differences: truncation O(ε²·|f'''|), round-off O(1e-16·|E|/ε).
        assert!(
            max_g_err <= 1e-6 * gnorm.max(1.0),
            "gradient error {max_g_err:.3e} vs |g| {gnorm:.3e}"
        );
        assert!(
            max_h_err <= 1e-6 * h_scale,
            "Hessian error {max_h_err:.3e} vs scale {h_scale:.3e}"
        );
        // Symmetry.
        for i in 0..n {
            for j in 0..i {
                assert!((h[i][j] - h[j][i]).abs() <= 1e-10 * h_scale);
            }
        }
    }
}

#[test]
fn energy_invariant_under_rigid_motion() {
    let mut rng = Rng::new(11);
    for (scene, param) in scenes() {
        let shell = scene.shell_at(param).unwrap();
        let x = random_state(&shell, &mut rng, 0.08, 0.03);
        let e0 = shell.energy(&x).unwrap();
        // Rotation by Rodrigues' formula about a random axis, plus a translation.
        let axis = nalgebra::Vector3::new(rng.uniform(), rng.uniform(), rng.uniform()).normalize();
        let rot = nalgebra::Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(axis), 1.1);
        let shift = nalgebra::Vector3::new(3.0, -2.0, 5.0);
        let mut y = x.clone();
        for v in 0..shell.n_vertices() {
            let p = rot * shell.position(&x, v) + shift;
            y[3 * v..3 * v + 3].copy_from_slice(p.as_slice());
        }
        let e1 = shell.energy(&y).unwrap();
        assert!((e1 - e0).abs() <= 1e-11 * e0.abs(), "{e0} vs {e1}");
        // The gradient is orthogonal to the six rigid velocity fields.
        let n = shell.n_dofs();
        let mut g = vec![0.0; n];
        shell.evaluate(&x, &mut g, None).unwrap();
        let gnorm = g.iter().map(|v| v * v).sum::<f64>().sqrt();
        for k in 0..3 {
            let t: f64 = (0..shell.n_vertices()).map(|v| g[3 * v + k]).sum();
            assert!(t.abs() <= 1e-10 * gnorm, "net force {t}");
        }
    }
}

#[test]
fn flat_reference_is_stress_free_at_rest() {
    for (scene, _) in scenes() {
        let rest = scene.design.param_rest();
        let shell = scene.shell_at(rest).unwrap();
        let x = shell.flat_state();
        let e = shell.energy(&x).unwrap();
        let mut g = vec![0.0; shell.n_dofs()];
        shell.evaluate(&x, &mut g, None).unwrap();
        // Scale: the energy of a 1% uniform stretch of the same shell.
        let mut y = x.clone();
        for v in 0..shell.n_vertices() {
            y[3 * v] *= 1.01;
            y[3 * v + 1] *= 1.01;
        }
        let scale = shell.energy(&y).unwrap();
        let gmax = g.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(
            e.abs() < 1e-12 * scale,
            "rest energy {e:.3e} vs scale {scale:.3e}"
        );
        assert!(
            gmax < 1e-10 * scale,
            "rest gradient {gmax:.3e} vs scale {scale:.3e}"
        );
    }
}

/// The director-only assembly (relaxing the angles with the positions held) is the full
/// assembly's restriction to the angles: same energy, the same gradient entries at the
/// angles, and per face the same 3×3 angle block of the local Hessian, on random curved
/// states of every layer-law variant (to round-off: both come from the same strains).
#[test]
fn director_assembly_is_the_angle_block_of_the_full_one() {
    let mut rng = Rng::new(0xd1ec_7025);
    for (scene, t) in scenes() {
        let shell = scene.shell_at(t).unwrap();
        let x = random_state(&shell, &mut rng, 0.05, 0.05);
        let n = shell.n_dofs();
        let nv3 = 3 * shell.n_vertices();
        let mut full_blocks = Vec::new();
        let mut g_full = vec![0.0; n];
        let mut sink = |_: usize, h: &LocalHess| {
            full_blocks.push(std::array::from_fn::<_, 3, _>(|a| {
                std::array::from_fn::<_, 3, _>(|b| h[(18 + a, 18 + b)])
            }))
        };
        let e_full = shell.evaluate(&x, &mut g_full, Some(&mut sink)).unwrap();
        let (mut g_dir, mut g_abs) = (vec![0.0; n], vec![0.0; n]);
        let mut dir_blocks = Vec::new();
        let e_dir = shell
            .evaluate_directors(&x, &mut g_dir, &mut g_abs, &mut |_, h| dir_blocks.push(*h))
            .unwrap();
        assert!(
            (e_full - e_dir).abs() <= 1e-12 * e_full.abs(),
            "{e_full} vs {e_dir}"
        );
        let g_scale = g_full.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for k in nv3..n {
            assert!(
                (g_full[k] - g_dir[k]).abs() <= 1e-10 * g_scale,
                "angle gradient {k}: {} vs {}",
                g_full[k],
                g_dir[k]
            );
        }
        assert!(g_dir[..nv3].iter().all(|&v| v == 0.0));
        assert_eq!(full_blocks.len(), dir_blocks.len());
        for (f, (a, b)) in full_blocks.iter().zip(&dir_blocks).enumerate() {
            let scale = a
                .iter()
                .flatten()
                .fold(0.0f64, |m, v| m.max(v.abs()))
                .max(1e-300);
            for i in 0..3 {
                for j in 0..3 {
                    assert!(
                        (a[i][j] - b[i][j]).abs() <= 1e-10 * scale,
                        "face {f} block ({i}, {j}): {} vs {}",
                        a[i][j],
                        b[i][j]
                    );
                }
            }
        }
    }
}
