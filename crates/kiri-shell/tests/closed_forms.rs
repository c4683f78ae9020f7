//! Forward-solver checks against closed forms (docs/verification.md).
//!
//! The strip and the uniform-disc refinement set St Venant–Kirchhoff layers explicitly (the
//! default is neo-Hookean): the closed forms are small-strain elasticity, which that energy
//! integrates exactly through the thickness, so the checks measure the discretization alone
//! and keep the figures docs/verification.md lists.

use kiri_shell::analysis::prestretched_bilayer_curvature;
use kiri_shell::design::{paper_vhb, Design};
use kiri_shell::forward::simulate;

fn design(json: &str) -> Design {
    let d: Design = serde_json::from_str(json).expect("test design parses");
    d.validate().expect("test design is valid");
    d
}

/// Uncut paper-vhb disc at λ = 1.001: κR²/h ≈ 0.12, so the height is κR²/2 up to a
/// membrane correction of ~0.05·(κR²/h)² ≈ 0.1%; κ from Timoshenko's bimetal formula
/// (plate form) with mismatch ε = 1 − 1/λ and the bottom layer thinned by λ². Both
/// material laws (they share the small-strain moduli; neo-Hookean is integrated through
/// the thickness by quadrature, so this also checks that quadrature).
#[test]
fn small_prestretch_matches_laminate_theory() {
    let lambda = 1.001;
    for law in ["stvk", "neo_hookean"] {
        let d = design(&format!(
            r#"{{"kind":"bilayer","radius_mm":20,"layers":"paper-vhb","lambda":1.001,
                "material_law":"{law}","mesh":{{"edge_mm":1.5}}}}"#
        ));
        let sim = simulate(&d, &mut |_| {}).expect("converges");
        let (b, t) = paper_vhb();
        let kappa = prestretched_bilayer_curvature(&b, &t, lambda);
        let expected = kappa * 20.0 * 20.0 / 2.0;
        let h = sim.metrics.as_ref().unwrap().height_mm;
        eprintln!("{law}: H = {h:.6} mm, laminate κR²/2 = {expected:.6} mm");
        assert!(
            (h - expected).abs() <= 0.01 * expected,
            "{law}: height {h:.6} mm vs laminate κR²/2 = {expected:.6} mm"
        );
        assert!(sim.inertia.negative == 0, "the small-λ cup is stable");
        assert_eq!(sim.metrics.as_ref().unwrap().mode_k, 0);
    }
}

/// A strip with natural curvature κ0 and length 2π/κ0 rolls into a closed ring: the two
/// end edges meet (gap < 1% of L). Continuation in κ0 takes it through a full turn.
#[test]
fn strip_with_natural_curvature_closes_into_ring() {
    let length = 100.0;
    let kappa0 = 2.0 * std::f64::consts::PI / length;
    let d = design(&format!(
        r#"{{"kind":"uniform","material_law":"stvk","domain":{{"strip":{{"length_mm":{length},"width_mm":0.5}}}},
            "layer":{{"thickness_mm":0.1,"youngs_kpa":300,"poisson":0.3}},
            "kappa0_per_mm":{kappa0},"mesh":{{"edge_mm":0.5}},
            "solver":{{"continuation":{{"max_step":{}}}}}}}"#,
        kappa0 / 8.0
    ));
    let sim = simulate(&d, &mut |s| {
        eprintln!("κ0 = {:.5}: {} iterations", s.param, s.iterations)
    })
    .expect("ring converges");
    let pos = sim.positions();
    let verts = &sim.scene.mesh.vertices;
    let end_mean = |x0: f64| {
        let ids: Vec<usize> = (0..verts.len())
            .filter(|&v| (verts[v][0] - x0).abs() < 1e-9)
            .collect();
        let mut m = [0.0; 3];
        for &v in &ids {
            for k in 0..3 {
                m[k] += pos[v][k] / ids.len() as f64;
            }
        }
        m
    };
    let (a, b) = (end_mean(0.0), end_mean(length));
    let gap = ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt();
    eprintln!("ring gap {gap:.4} mm");
    assert!(
        gap < 0.01 * length,
        "ring gap {gap:.4} mm ≥ 1% of L = {length} mm"
    );
    // And it is a ring, not a flat strip: the centre line's far point is ~2/κ0 away.
    let far = pos
        .iter()
        .map(|p| ((p[0] - a[0]).powi(2) + (p[1] - a[1]).powi(2) + (p[2] - a[2]).powi(2)).sqrt())
        .fold(0.0, f64::max);
    assert!(
        (far - 2.0 / kappa0).abs() < 0.05 * 2.0 / kappa0,
        "ring diameter {far:.3} mm"
    );
}

/// Uniform disc R = 20 mm, h = 2.1 mm, E = 300 kPa, ν = 0.45, κ0 = 0.025/mm on four
/// unstructured meshes: fit H(h) = H∞ + C·hᵖ to the four heights and check the order p.
/// The mid-edge (Morley-type) element's displacement order is about 2.
#[test]
fn uniform_disc_height_converges_under_refinement() {
    let mut pts = Vec::new();
    for edge in [2.0, 1.4, 1.0, 0.7] {
        let d = design(&format!(
            r#"{{"kind":"uniform","material_law":"stvk","domain":{{"disc":{{"radius_mm":20}}}},
                "layer":{{"thickness_mm":2.1,"youngs_kpa":300,"poisson":0.45}},
                "kappa0_per_mm":0.025,"mesh":{{"edge_mm":{edge}}}}}"#
        ));
        let sim = simulate(&d, &mut |_| {}).expect("converges");
        let area: f64 = (0..sim.scene.mesh.faces.len())
            .map(|f| sim.scene.mesh.signed_area(f))
            .sum();
        let h_eff = (4.0 * area / (3f64.sqrt() * sim.scene.mesh.faces.len() as f64)).sqrt();
        pts.push((h_eff, sim.metrics.as_ref().unwrap().height_mm));
    }
    // Grid search for p with H∞, C by linear least squares for each p.
    let fit = |p: f64| {
        let n = pts.len() as f64;
        let (sx, sy): (f64, f64) = pts
            .iter()
            .fold((0.0, 0.0), |a, (h, y)| (a.0 + h.powf(p), a.1 + y));
        let sxx: f64 = pts.iter().map(|(h, _)| h.powf(2.0 * p)).sum();
        let sxy: f64 = pts.iter().map(|(h, y)| h.powf(p) * y).sum();
        let c = (n * sxy - sx * sy) / (n * sxx - sx * sx);
        let h_inf = (sy - c * sx) / n;
        let res: f64 = pts
            .iter()
            .map(|(h, y)| (y - h_inf - c * h.powf(p)).powi(2))
            .sum();
        (res, h_inf, c)
    };
    let (mut best_p, mut best) = (0.0, f64::INFINITY);
    for i in 0..=300 {
        let p = 0.5 + i as f64 * 0.01;
        let (r, _, _) = fit(p);
        if r < best {
            best = r;
            best_p = p;
        }
    }
    let (_, h_inf, _) = fit(best_p);
    eprintln!("uniform disc: heights {pts:?}, fitted order {best_p:.2}, H∞ = {h_inf:.5} mm");
    assert!((1.5..=3.0).contains(&best_p), "observed order {best_p}");
    // Monotone approach and a finest-mesh error under 0.5%.
    let finest = pts.last().unwrap().1;
    assert!((finest - h_inf).abs() < 0.005 * h_inf);
}

/// Same answer bit for bit whatever the thread count (deterministic assembly order).
#[test]
fn result_independent_of_thread_count() {
    let d = design(
        r#"{"kind":"bilayer","radius_mm":10,"layers":"paper-vhb","lambda":1.05,
            "pattern":{"n_c":6,"gap_rad":0.2,"inner_ratio":0.4},"mesh":{"edge_mm":1.5}}"#,
    );
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| simulate(&d, &mut |_| {}).expect("converges").x)
    };
    let a = run(1);
    let b = run(2);
    assert!(a == b, "states differ between 1 and 2 threads");
}
