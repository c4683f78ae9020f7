//! Adjoint gradients against central finite differences of the re-solved equilibrium, and
//! Taylor tests (remainder slope 2), for every objective and parameter family.

use kiri_adjoint::{sensitivities, Energy, Height, Objective, RimMode, Weighted};
use kiri_shell::design::Design;
use kiri_shell::scene::Scene;
use kiri_shell::solve::newton::{NewtonSettings, NewtonSolver};

const LAMBDA: f64 = 1.06;

fn scene() -> Scene {
    let d: Design = serde_json::from_str(
        r#"{"kind":"bilayer","radius_mm":8,"layers":"paper-vhb","lambda":1.06,
            "pattern":{"n_c":4,"gap_rad":0.35,"inner_ratio":0.4},"mesh":{"edge_mm":1.3}}"#,
    )
    .unwrap();
    Scene::new(&d).unwrap()
}

fn settings() -> NewtonSettings {
    NewtonSettings {
        rel_tol: 1e-13,
        max_iterations: 100,
        ..Default::default()
    }
}

/// Equilibrium at `param` from `x0` (tight tolerance: the round-off floor).
fn solve(scene: &Scene, newton: &mut NewtonSolver, param: f64, x0: &[f64]) -> Vec<f64> {
    let shell = scene.shell_at(param).unwrap();
    let mut x = x0.to_vec();
    newton.solve(&shell, &mut x, None).unwrap();
    x
}

/// The scene with R changed by `dr` and the state `x` scaled to it (a Newton start).
fn scaled(scene: &Scene, x: &[f64], dr: f64) -> (Scene, Vec<f64>) {
    let sc = kiri_adjoint::sensitivity::scaled_scene(scene, dr);
    let k = sc.size_mm / scene.size_mm;
    let nv3 = 3 * sc.mesh.vertices.len();
    let x0 = x
        .iter()
        .enumerate()
        .map(|(i, v)| if i < nv3 { v * k } else { *v })
        .collect();
    (sc, x0)
}

fn value(scene: &Scene, param: f64, x: &[f64], j: &dyn Objective) -> f64 {
    let shell = scene.shell_at(param).unwrap();
    let ctx = kiri_adjoint::objective::Context {
        scene,
        shell: &shell,
        param,
    };
    let mut g = vec![0.0; shell.n_dofs()];
    j.evaluate(&ctx, x, &mut g)
}

fn objectives() -> Vec<(&'static str, Box<dyn Objective>)> {
    vec![
        ("height", Box::new(Height)),
        ("energy", Box::new(Energy)),
        ("rim mode 4", Box::new(RimMode(4))),
        (
            "weighted",
            Box::new(Weighted(vec![
                (0.7, Box::new(Height)),
                (0.002, Box::new(Energy)),
            ])),
        ),
    ]
}

#[test]
fn load_and_coverage_gradients_match_finite_differences() {
    let mut scene = scene();
    let shell0 = scene.shell_at(1.0).unwrap();
    let mut newton = NewtonSolver::new(&shell0, &scene.pins, settings()).unwrap();
    let x_star = solve(&scene, &mut newton, LAMBDA, &shell0.flat_state());
    for (name, j) in objectives() {
        // Adjoint (re-solve first so the factorization held is at x*).
        let x = solve(&scene, &mut newton, LAMBDA, &x_star);
        let s = sensitivities(&scene, &mut newton, &x, LAMBDA, j.as_ref()).unwrap();
        // Load: central FD of the re-solved objective.
        let dl = 1e-4;
        let jp = value(
            &scene,
            LAMBDA + dl,
            &solve(&scene, &mut newton, LAMBDA + dl, &x),
            j.as_ref(),
        );
        let jm = value(
            &scene,
            LAMBDA - dl,
            &solve(&scene, &mut newton, LAMBDA - dl, &x),
            j.as_ref(),
        );
        let fd = (jp - jm) / (2.0 * dl);
        let rel = (s.d_load - fd).abs() / fd.abs();
        eprintln!(
            "{name}: dJ/dλ adjoint {:.10e}, FD {fd:.10e}, rel {rel:.2e}",
            s.d_load
        );
        assert!(rel <= 1e-5, "{name}: dJ/dλ relative error {rel:.2e}");
        // Radius: re-solve on the reference scaled by (R ± δ)/R.
        let j_at_r = |newton: &mut NewtonSolver, dr: f64| {
            let (sc, x0) = scaled(&scene, &x, dr);
            let xs = solve(&sc, newton, LAMBDA, &x0);
            value(&sc, LAMBDA, &xs, j.as_ref())
        };
        let dr = 1e-3;
        let fd_r = (j_at_r(&mut newton, dr) - j_at_r(&mut newton, -dr)) / (2.0 * dr);
        let rel_r = (s.d_radius - fd_r).abs() / fd_r.abs();
        eprintln!(
            "{name}: dJ/dR adjoint {:.10e}, FD {fd_r:.10e}, rel {rel_r:.2e}",
            s.d_radius
        );
        assert!(rel_r <= 1e-5, "{name}: dJ/dR relative error {rel_r:.2e}");
        let rem_r = |newton: &mut NewtonSolver, t: f64| {
            (j_at_r(newton, t) - s.value - t * s.d_radius).abs()
        };
        let (q1, q2) = (rem_r(&mut newton, 0.4), rem_r(&mut newton, 0.2));
        let slope = (q1 / q2).log2();
        eprintln!("{name}: R Taylor remainders {q1:.3e}, {q2:.3e}, slope {slope:.2}");
        assert!((slope - 2.0).abs() < 0.3, "{name}: R Taylor slope {slope}");
        // Taylor: remainder J(λ+t) − J(λ) − t·dJ/dλ is O(t²).
        let mut rem = |t: f64| {
            let jt = value(
                &scene,
                LAMBDA + t,
                &solve(&scene, &mut newton, LAMBDA + t, &x),
                j.as_ref(),
            );
            (jt - s.value - t * s.d_load).abs()
        };
        let (r1, r2) = (rem(4e-3), rem(2e-3));
        let slope = (r1 / r2).log2();
        eprintln!("{name}: Taylor remainders {r1:.3e}, {r2:.3e}, slope {slope:.2}");
        assert!((slope - 2.0).abs() < 0.3, "{name}: Taylor slope {slope}");
        // Coverage field: FD on the faces with the largest sensitivities and a few others.
        let nf = s.d_coverage.len();
        let norm = s.d_coverage.iter().map(|v| v * v).sum::<f64>().sqrt();
        let mut order: Vec<usize> = (0..nf).collect();
        order.sort_by(|&a, &b| s.d_coverage[b].abs().total_cmp(&s.d_coverage[a].abs()));
        let faces: Vec<usize> = order
            .iter()
            .take(3)
            .cloned()
            .chain([0, nf / 2, nf - 1])
            .collect();
        let mut dir = vec![0.0; nf];
        for &f in &faces {
            let dr = 1e-4;
            let base = scene.coverage[f];
            scene.coverage[f] = base + dr;
            let xp = solve(&scene, &mut newton, LAMBDA, &x);
            let jp = value(&scene, LAMBDA, &xp, j.as_ref());
            scene.coverage[f] = base - dr;
            let xm = solve(&scene, &mut newton, LAMBDA, &x);
            let jm = value(&scene, LAMBDA, &xm, j.as_ref());
            scene.coverage[f] = base;
            let fd = (jp - jm) / (2.0 * dr);
            let err = (s.d_coverage[f] - fd).abs();
            assert!(
                err <= 1e-5 * s.d_coverage[f].abs().max(1e-3 * norm),
                "{name}: face {f}: adjoint {:.6e}, FD {fd:.6e}",
                s.d_coverage[f]
            );
            dir[f] = 1.0;
        }
        // Taylor along a coverage direction (the checked faces together).
        let dj: f64 = dir.iter().zip(&s.d_coverage).map(|(d, g)| d * g).sum();
        let mut rem_c = |t: f64| {
            for (f, d) in dir.iter().enumerate() {
                scene.coverage[f] += t * d;
            }
            let xt = solve(&scene, &mut newton, LAMBDA, &x);
            let jt = value(&scene, LAMBDA, &xt, j.as_ref());
            for (f, d) in dir.iter().enumerate() {
                scene.coverage[f] -= t * d;
            }
            (jt - s.value - t * dj).abs()
        };
        let (c1, c2) = (rem_c(0.01), rem_c(0.005));
        let slope = (c1 / c2).log2();
        eprintln!("{name}: coverage Taylor remainders {c1:.3e}, {c2:.3e}, slope {slope:.2}");
        assert!(
            (slope - 2.0).abs() < 0.3,
            "{name}: coverage Taylor slope {slope}"
        );
    }
}

/// The objectives measure what the summary reports: height and rim amplitude agree with the
/// analysis module's `height_mm` and `rim_fourier.amplitude[k]`.
#[test]
fn objectives_match_reported_metrics() {
    let scene = scene();
    let shell0 = scene.shell_at(1.0).unwrap();
    let mut newton = NewtonSolver::new(&shell0, &scene.pins, settings()).unwrap();
    let x = solve(&scene, &mut newton, LAMBDA, &shell0.flat_state());
    let deformed: Vec<[f64; 3]> = (0..scene.mesh.vertices.len())
        .map(|v| [x[3 * v], x[3 * v + 1], x[3 * v + 2]])
        .collect();
    let m = kiri_shell::analysis::shape_metrics(
        &deformed,
        &scene.mesh.vertices,
        scene.center_vertex,
        &scene.rim,
        8.0,
    )
    .unwrap();
    let h = value(&scene, LAMBDA, &x, &Height);
    assert!(
        (h - m.height_mm).abs() <= 1e-12 * m.height_mm,
        "{h} vs {}",
        m.height_mm
    );
    for k in [2, 4] {
        let a = value(&scene, LAMBDA, &x, &RimMode(k));
        let b = m.rim_fourier.amplitude[k];
        assert!((a - b).abs() <= 1e-9 * b.max(1e-12), "k = {k}: {a} vs {b}");
    }
}

/// dμ/dλ, dμ/dR and dμ/dρ_f of the lowest eigenvalue against central differences of μ at
/// re-solved equilibria.
#[test]
fn stability_margin_derivatives_match_finite_differences() {
    let mut scene = scene();
    let shell0 = scene.shell_at(1.0).unwrap();
    let mut newton = NewtonSolver::new(&shell0, &scene.pins, settings()).unwrap();
    let x = solve(&scene, &mut newton, LAMBDA, &shell0.flat_state());
    let m = kiri_adjoint::margin_sensitivity(&scene, &mut newton, &x, LAMBDA).unwrap();
    assert!(
        m.next > 1.5 * m.mu,
        "lowest eigenvalue is simple here ({} vs {})",
        m.mu,
        m.next
    );
    let eig = kiri_shell::solve::eigen::EigenSettings {
        nev: 2,
        guard: 6,
        tol: 1e-12,
        max_iterations: 800,
    };
    let mu_at = |scene: &Scene, newton: &mut NewtonSolver, lam: f64, x0: &[f64]| {
        let xs = solve(scene, newton, lam, x0);
        let shell = scene.shell_at(lam).unwrap();
        newton.lowest_eigenpairs(&shell, &xs, &eig).unwrap().values[0]
    };
    let d = 1e-4;
    let fd = (mu_at(&scene, &mut newton, LAMBDA + d, &x)
        - mu_at(&scene, &mut newton, LAMBDA - d, &x))
        / (2.0 * d);
    let rel = (m.d_load - fd).abs() / fd.abs();
    eprintln!(
        "dμ/dλ: {:.8e} vs FD {fd:.8e} (rel {rel:.2e}); μ = {:.4e}, next {:.4e}",
        m.d_load, m.mu, m.next
    );
    assert!(rel <= 1e-5, "dμ/dλ relative error {rel:.2e}");
    // Radius.
    let dr = 1e-3;
    let (sp, xp) = scaled(&scene, &x, dr);
    let (sm, xm) = scaled(&scene, &x, -dr);
    let fd_r =
        (mu_at(&sp, &mut newton, LAMBDA, &xp) - mu_at(&sm, &mut newton, LAMBDA, &xm)) / (2.0 * dr);
    let rel_r = (m.d_radius - fd_r).abs() / fd_r.abs();
    eprintln!(
        "dμ/dR: {:.8e} vs FD {fd_r:.8e} (rel {rel_r:.2e})",
        m.d_radius
    );
    assert!(rel_r <= 1e-5, "dμ/dR relative error {rel_r:.2e}");
    // Coverage, on the three most sensitive faces.
    let norm = m.d_coverage.iter().map(|v| v * v).sum::<f64>().sqrt();
    let mut order: Vec<usize> = (0..m.d_coverage.len()).collect();
    order.sort_by(|&a, &b| m.d_coverage[b].abs().total_cmp(&m.d_coverage[a].abs()));
    for &f in order.iter().take(3) {
        let base = scene.coverage[f];
        let dc = 1e-4;
        scene.coverage[f] = base + dc;
        let up = mu_at(&scene, &mut newton, LAMBDA, &x);
        scene.coverage[f] = base - dc;
        let dn = mu_at(&scene, &mut newton, LAMBDA, &x);
        scene.coverage[f] = base;
        let fd_c = (up - dn) / (2.0 * dc);
        eprintln!("dμ/dρ[{f}]: {:.8e} vs FD {fd_c:.8e}", m.d_coverage[f]);
        assert!(
            (m.d_coverage[f] - fd_c).abs() <= 1e-5 * m.d_coverage[f].abs().max(1e-3 * norm),
            "face {f}"
        );
    }
}
