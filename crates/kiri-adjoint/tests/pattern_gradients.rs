//! Cut-geometry gradients (r̄, per-gap widths) through the smooth coverage field, against
//! central differences of the re-solved smooth model, for two objectives.

use kiri_adjoint::objective::Context;
use kiri_adjoint::{sensitivities, Height, Objective, RimMode, SmoothPattern};
use kiri_shell::design::Design;
use kiri_shell::scene::Scene;
use kiri_shell::solve::newton::{NewtonSettings, NewtonSolver};

const LAMBDA: f64 = 1.06;

fn base_scene() -> Scene {
    let d: Design = serde_json::from_str(
        r#"{"kind":"bilayer","radius_mm":8,"layers":"paper-vhb","lambda":1.06,"mesh":{"edge_mm":1.0}}"#,
    )
    .unwrap();
    Scene::new(&d).unwrap()
}

fn pattern() -> SmoothPattern {
    SmoothPattern {
        radius_mm: 8.0,
        inner_ratio: 0.4,
        gaps: vec![0.35, 0.3, 0.4, 0.35],
        phase_rad: 0.2,
        width_mm: 1.0,
    }
}

fn apply(scene: &mut Scene, p: &SmoothPattern) {
    scene.coverage = p
        .faces(&scene.mesh.vertices, &scene.mesh.faces)
        .iter()
        .map(|c| c.value)
        .collect();
}

fn solve(scene: &Scene, newton: &mut NewtonSolver, x0: &[f64]) -> Vec<f64> {
    let shell = scene.shell_at(LAMBDA).unwrap();
    let mut x = x0.to_vec();
    newton.solve(&shell, &mut x, None).unwrap();
    x
}

fn value(scene: &Scene, x: &[f64], j: &dyn Objective) -> f64 {
    let shell = scene.shell_at(LAMBDA).unwrap();
    let ctx = Context {
        scene,
        shell: &shell,
        param: LAMBDA,
    };
    let mut g = vec![0.0; shell.n_dofs()];
    j.evaluate(&ctx, x, &mut g)
}

#[test]
fn inner_ratio_and_gap_width_gradients_match_finite_differences() {
    let mut scene = base_scene();
    let p0 = pattern();
    apply(&mut scene, &p0);
    let shell0 = scene.shell_at(1.0).unwrap();
    let settings = NewtonSettings {
        rel_tol: 1e-13,
        max_iterations: 100,
        ..Default::default()
    };
    let mut newton = NewtonSolver::new(&shell0, &scene.pins, settings).unwrap();
    let x_star = solve(&scene, &mut newton, &shell0.flat_state());
    let objectives: Vec<(&str, Box<dyn Objective>)> = vec![
        ("height", Box::new(Height)),
        ("rim mode 4", Box::new(RimMode(4))),
    ];
    for (name, j) in objectives {
        let x = solve(&scene, &mut newton, &x_star);
        let s = sensitivities(&scene, &mut newton, &x, LAMBDA, j.as_ref()).unwrap();
        let cover = p0.faces(&scene.mesh.vertices, &scene.mesh.faces);
        let (d_r, d_g) = p0.chain(&cover, &s.d_coverage);
        let fd = |scene: &mut Scene,
                  newton: &mut NewtonSolver,
                  change: &dyn Fn(&mut SmoothPattern, f64)| {
            let h = 1e-4;
            let mut q = p0.clone();
            change(&mut q, h);
            apply(scene, &q);
            let jp = value(scene, &solve(scene, newton, &x), j.as_ref());
            let mut q = p0.clone();
            change(&mut q, -h);
            apply(scene, &q);
            let jm = value(scene, &solve(scene, newton, &x), j.as_ref());
            apply(scene, &p0);
            (jp - jm) / (2.0 * h)
        };
        let fd_r = fd(&mut scene, &mut newton, &|q, h| q.inner_ratio += h);
        let fd_g1 = fd(&mut scene, &mut newton, &|q, h| q.gaps[1] += h);
        eprintln!(
            "{name}: dJ/dr̄ {d_r:.8e} vs {fd_r:.8e}; dJ/dθ₁ {:.8e} vs {fd_g1:.8e}",
            d_g[1]
        );
        assert!((d_r - fd_r).abs() <= 1e-5 * fd_r.abs(), "{name}: dJ/dr̄");
        assert!(
            (d_g[1] - fd_g1).abs() <= 1e-5 * fd_g1.abs(),
            "{name}: dJ/dθ₁"
        );
        // Taylor along (r̄, dθ₁) together.
        let mut rem = |t: f64| {
            let mut q = p0.clone();
            q.inner_ratio += t;
            q.gaps[1] += t;
            apply(&mut scene, &q);
            let jt = value(&scene, &solve(&scene, &mut newton, &x), j.as_ref());
            apply(&mut scene, &p0);
            (jt - s.value - t * (d_r + d_g[1])).abs()
        };
        let (r1, r2) = (rem(0.02), rem(0.01));
        let slope = (r1 / r2).log2();
        eprintln!("{name}: pattern Taylor remainders {r1:.3e}, {r2:.3e}, slope {slope:.2}");
        assert!(
            (slope - 2.0).abs() < 0.3,
            "{name}: pattern Taylor slope {slope}"
        );
    }
}
