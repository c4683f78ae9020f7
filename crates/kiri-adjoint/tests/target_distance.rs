//! Two-way target distance after rigid alignment: recovers a rigidly moved copy of the
//! shell (D ≈ 0), its x-gradient matches directional differences, and its adjoint λ-derivative
//! matches differences of the re-solved equilibrium.

use kiri_adjoint::objective::Context;
use kiri_adjoint::{sensitivities, Objective, TargetDistance};
use kiri_mesh::TargetSurface;
use kiri_shell::design::Design;
use kiri_shell::scene::Scene;
use kiri_shell::solve::newton::{NewtonSettings, NewtonSolver};

const LAMBDA: f64 = 1.06;

/// A cut disc solved to 1e-13. Its layers are St Venant–Kirchhoff, set explicitly (the
/// default is neo-Hookean): the 1e-5 and 1e-8 tolerances below were set against its
/// round-off; the neo-Hookean derivatives of the target distance, which the optimizer uses,
/// are checked in kiri-optimize/tests/derivatives.rs.
fn setup() -> (Scene, NewtonSolver, Vec<f64>) {
    let d: Design = serde_json::from_str(
        r#"{"kind":"bilayer","material_law":"stvk","radius_mm":8,"layers":"paper-vhb","lambda":1.06,
            "pattern":{"n_c":4,"gap_rad":0.35,"inner_ratio":0.4},"mesh":{"edge_mm":1.3}}"#,
    )
    .unwrap();
    let scene = Scene::new(&d).unwrap();
    let shell0 = scene.shell_at(1.0).unwrap();
    let settings = NewtonSettings {
        rel_tol: 1e-13,
        max_iterations: 100,
        ..Default::default()
    };
    let mut newton = NewtonSolver::new(&shell0, &scene.pins, settings).unwrap();
    let shell = scene.shell_at(LAMBDA).unwrap();
    let mut x = shell0.flat_state();
    newton.solve(&shell, &mut x, None).unwrap();
    (scene, newton, x)
}

fn value(scene: &Scene, param: f64, x: &[f64], j: &dyn Objective) -> (f64, Vec<f64>) {
    let shell = scene.shell_at(param).unwrap();
    let ctx = Context {
        scene,
        shell: &shell,
        param,
    };
    let mut g = vec![0.0; shell.n_dofs()];
    let v = j.evaluate(&ctx, x, &mut g);
    (v, g)
}

#[test]
fn rigidly_moved_copy_aligns_to_zero_distance() {
    let (scene, _, x) = setup();
    let rot = nalgebra::Rotation3::from_euler_angles(0.7, -0.4, 2.1);
    let shift = nalgebra::Vector3::new(3.0, -1.0, 5.0);
    let vertices: Vec<[f64; 3]> = (0..scene.mesh.vertices.len())
        .map(|v| {
            let p = rot * nalgebra::Vector3::new(x[3 * v], x[3 * v + 1], x[3 * v + 2]) + shift;
            [p[0], p[1], p[2]]
        })
        .collect();
    let j = TargetDistance::new(TargetSurface {
        vertices,
        faces: scene.mesh.faces.clone(),
    })
    .unwrap();
    let al = j.align(&x, &scene.mesh.faces, scene.mesh.vertices.len());
    assert!(
        al.max_mm < 1e-6,
        "Hausdorff {} mm after alignment",
        al.max_mm
    );
}

#[test]
fn gradient_and_adjoint_match_finite_differences() {
    let (scene, mut newton, x) = setup();
    let j = TargetDistance::new(TargetSurface::hemisphere(7.0, 12)).unwrap();
    let (v0, g) = value(&scene, LAMBDA, &x, &j);
    assert!(v0 > 0.0);
    // Directional derivative along a smooth direction (a tilt-and-bend field).
    let nv = scene.mesh.vertices.len();
    let mut dir = vec![0.0; x.len()];
    for v in 0..nv {
        let p = scene.mesh.vertices[v];
        dir[3 * v + 2] = 0.01 * (p[0] * p[0] - 0.5 * p[1] * p[1]) / 64.0;
        dir[3 * v] = 0.003 * p[1] / 8.0;
    }
    let eps = 1e-5;
    let xp: Vec<f64> = x.iter().zip(&dir).map(|(a, b)| a + eps * b).collect();
    let xm: Vec<f64> = x.iter().zip(&dir).map(|(a, b)| a - eps * b).collect();
    let fd = (value(&scene, LAMBDA, &xp, &j).0 - value(&scene, LAMBDA, &xm, &j).0) / (2.0 * eps);
    let an: f64 = g.iter().zip(&dir).map(|(a, b)| a * b).sum();
    eprintln!("directional: analytic {an:.8e}, FD {fd:.8e}");
    assert!(
        (an - fd).abs() <= 1e-5 * fd.abs(),
        "directional derivative {an} vs {fd}"
    );
    // Adjoint dD/dλ against the re-solved equilibrium.
    let s = sensitivities(&scene, &mut newton, &x, LAMBDA, &j).unwrap();
    let dl = 1e-4;
    let resolve = |newton: &mut NewtonSolver, lam: f64| {
        let shell = scene.shell_at(lam).unwrap();
        let mut y = x.clone();
        newton.solve(&shell, &mut y, None).unwrap();
        value(&scene, lam, &y, &j).0
    };
    let fd = (resolve(&mut newton, LAMBDA + dl) - resolve(&mut newton, LAMBDA - dl)) / (2.0 * dl);
    eprintln!("dD/dλ: adjoint {:.8e}, FD {fd:.8e}", s.d_load);
    assert!(
        (s.d_load - fd).abs() <= 1e-5 * fd.abs(),
        "dD/dλ {} vs {fd}",
        s.d_load
    );
    let r1 = (resolve(&mut newton, LAMBDA + 8e-3) - s.value - 8e-3 * s.d_load).abs();
    let r2 = (resolve(&mut newton, LAMBDA + 4e-3) - s.value - 4e-3 * s.d_load).abs();
    let slope = (r1 / r2).log2();
    eprintln!("target distance Taylor remainders {r1:.3e}, {r2:.3e}, slope {slope:.2}");
    assert!((slope - 2.0).abs() < 0.3, "Taylor slope {slope}");
}

#[test]
fn alignment_converges_and_warm_start_stays_put() {
    let (scene, _, x) = setup();
    let j = TargetDistance::new(TargetSurface::hemisphere(7.0, 12)).unwrap();
    let (faces, nv) = (&scene.mesh.faces, scene.mesh.vertices.len());
    let al = j.align(&x, faces, nv);
    assert!(al.converged, "{} iterations", al.iterations);
    // Restarting from the optimum takes a step or two and changes nothing measurable.
    let again = j.align_from(&x, faces, nv, Some(&al));
    assert!(again.converged && again.iterations <= 3, "{again:?}");
    assert!((again.value - al.value).abs() <= 1e-10 * al.value);
    // A perturbed start (0.05 rad, 0.3 mm) comes back to the same optimum.
    let rot = nalgebra::Rotation3::from_euler_angles(0.05, -0.03, 0.02).into_inner();
    let mut off = al.clone();
    off.rotation = rot * al.rotation;
    off.translation += nalgebra::Vector3::new(0.3, -0.2, 0.1);
    let back = j.align_from(&x, faces, nv, Some(&off));
    assert!(back.converged);
    assert!(
        (back.value - al.value).abs() <= 1e-8 * al.value,
        "{} vs {}",
        back.value,
        al.value
    );
    // The per-vertex distances pool into the RMS together with the target side.
    let d = j.vertex_distances(&x, nv, &al);
    assert_eq!(d.len(), nv);
    assert!(d.iter().all(|v| v.is_finite() && *v >= 0.0));
    assert!(d.iter().copied().fold(0.0, f64::max) <= al.max_mm + 1e-12);
}

#[test]
fn residual_jacobian_matches_finite_differences() {
    let (scene, _, x) = setup();
    let j = TargetDistance::new(TargetSurface::hemisphere(7.0, 12)).unwrap();
    let (faces, nv) = (&scene.mesh.faces, scene.mesh.vertices.len());
    let al = j.align(&x, faces, nv);
    let c = j.correspondences(&x, faces, nv, &al);
    let r0 = c.residuals();
    assert_eq!(r0.len(), c.len());
    // D = ½|r|² at the alignment.
    let d = 0.5 * r0.iter().map(|v| v * v).sum::<f64>();
    assert!(
        (d - al.value).abs() <= 1e-12 * al.value,
        "{d} vs {}",
        al.value
    );
    // A direction on every DOF (director angles too, which must not enter).
    let dir: Vec<f64> = (0..x.len())
        .map(|i| ((i as f64) * 0.37).sin() * if i < 3 * nv { 0.1 } else { 1.0 })
        .collect();
    let eps = 1e-4;
    let xp: Vec<f64> = x.iter().zip(&dir).map(|(a, b)| a + eps * b).collect();
    let xm: Vec<f64> = x.iter().zip(&dir).map(|(a, b)| a - eps * b).collect();
    let (rp, rm) = (c.residuals_at(&xp), c.residuals_at(&xm));
    let jv = c.jvp(&dir);
    let norm = jv.iter().map(|v| v * v).sum::<f64>().sqrt();
    let err = rp
        .iter()
        .zip(&rm)
        .zip(&jv)
        .map(|((p, m), a)| ((p - m) / (2.0 * eps) - a).powi(2))
        .sum::<f64>()
        .sqrt();
    assert!(
        norm > 0.0 && err <= 1e-7 * norm,
        "jvp error {err} of {norm}"
    );
    // The transpose: uᵀ(J v) = (Jᵀu)ᵀ v for u = r, and Jᵀr is the objective's gradient.
    let jt = c.vjp(&r0);
    let lhs: f64 = r0.iter().zip(&jv).map(|(a, b)| a * b).sum();
    let rhs: f64 = jt.iter().zip(&dir).map(|(a, b)| a * b).sum();
    assert!(
        (lhs - rhs).abs() <= 1e-12 * lhs.abs().max(1e-300),
        "{lhs} vs {rhs}"
    );
    let (_, g) = value(&scene, LAMBDA, &x, &j);
    let gerr = g
        .iter()
        .zip(&jt)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    let gmax = g.iter().map(|a| a.abs()).fold(0.0, f64::max);
    assert!(gerr <= 1e-12 * gmax, "gradient {gerr} of {gmax}");
    assert!(jt[3 * nv..].iter().all(|v| *v == 0.0));
}
