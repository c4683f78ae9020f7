//! The paper's kirigami disc (paper-vhb, R = 20 mm, n_c = 10, r̄ = 0.4, dθ = 0.1) followed by
//! continuation from the flat state to λ = 1.05, 1.15, 1.25 (coarse mesh, edge 1.5 mm).

use kiri_shell::design::Design;
use kiri_shell::forward::{simulate, Simulation};

/// Checks the forward run's self-intersection report against a brute-force count over all
/// vertex-disjoint face pairs, and that the summary carries it; returns the count.
fn reported_intersections(sim: &Simulation) -> usize {
    let x = sim.positions();
    let faces = &sim.scene.mesh.faces;
    let mut brute = 0;
    for a in 0..faces.len() {
        for b in a + 1..faces.len() {
            if faces[a].iter().any(|v| faces[b].contains(v)) {
                continue;
            }
            let (ta, tb) = (faces[a].map(|v| x[v]), faces[b].map(|v| x[v]));
            brute += kiri_mesh::triangles_intersect(ta, tb) as usize;
        }
    }
    let s = sim.summary();
    assert_eq!(sim.self_intersection.intersecting_pairs, brute);
    assert_eq!(s.self_intersections, brute);
    if brute > 0 {
        assert_eq!(s.min_clearance_mm, Some(0.0));
    } else {
        assert!(s.min_clearance_mm.is_some_and(|c| c > 0.0));
    }
    brute
}

/// The paper disc with St Venant–Kirchhoff layers, set explicitly (the default is
/// neo-Hookean): this is the St Venant–Kirchhoff half of the pair of checks, the neo-Hookean
/// one runs on a gap-resolving mesh below. Both check the contact-free model (contact
/// `auto` off), whose intersections must be reported.
fn paper_disc(lambda: f64) -> Design {
    let d: Design = serde_json::from_str(&format!(
        r#"{{"kind":"bilayer","material_law":"stvk","radius_mm":20,"layers":"paper-vhb",
            "pattern":{{"n_c":10,"gap_rad":0.1,"inner_ratio":0.4}},"lambda":{lambda},
            "mesh":{{"edge_mm":1.5}},"solver":{{"contact":{{"auto":false}}}}}}"#
    ))
    .unwrap();
    d.validate().unwrap();
    d
}

#[test]
fn paper_alpha_is_0_134() {
    let Design::Bilayer(b) = paper_disc(1.05) else {
        unreachable!()
    };
    let a = b.pattern.alpha().unwrap();
    assert!((a - 0.134).abs() < 5e-4, "α = {a}");
}

#[test]
fn paper_kirigami_disc_converges_by_continuation() {
    let mut heights = Vec::new();
    for lambda in [1.05, 1.15, 1.25] {
        let sim = simulate(&paper_disc(lambda), &mut |_| {})
            .unwrap_or_else(|e| panic!("λ = {lambda}: {e}"));
        let last = &sim.continuation.last;
        // Converged to the tolerance, on the minimizer the inertia certifies.
        assert!(last.residual <= 1e-8 * last.residual_reference || last.residual < 1e-6);
        assert_eq!(
            sim.inertia.negative, 0,
            "λ = {lambda}: a minimizer has no negative eigenvalue"
        );
        let m = sim.metrics.as_ref().unwrap();
        eprintln!(
            "λ = {lambda}: H/R = {:.4}, mode k = {}",
            m.height_mm / 20.0,
            m.mode_k
        );
        let crossings = reported_intersections(&sim);
        eprintln!("λ = {lambda}: {crossings} intersecting face pairs");
        // Up to λ = 1.15 the petals stay apart; at 1.25 the state may pass through itself
        // (no contact in the model), which must then be reported, as checked above.
        if lambda < 1.2 {
            assert_eq!(crossings, 0, "λ = {lambda}");
        }
        heights.push((lambda, m.height_mm / 20.0, m.mode_k));
    }
    // At λ = 1.05 the composite is an n_c-fold symmetric cup (no k ≥ 2 rim mode above 1% R)
    // whose height lies between the flat disc and a hemisphere.
    let (_, h105, k105) = heights[0];
    assert_eq!(k105, 0);
    assert!(h105 > 0.05 && h105 < 1.0);
    // The cup deepens from 1.05 to 1.15.
    assert!(heights[1].1 > h105);
}

/// With neo-Hookean layers and a mesh that resolves the gaps (edge 0.87 mm: the gaps are
/// 0.8–2 mm wide), continuation from flat reaches λ = 1.05, 1.15 and 1.25, each a minimizer
/// of the contact-free model by the inertia (at 1.25 it may pass through itself, which must
/// then be reported), and no bare gap face is squashed below half its rest area (the bottom
/// layer's rest area is 1/λ² of the reference). St Venant–Kirchhoff layers on this mesh
/// stall near λ ≈ 1.23 as gap faces collapse (README, current limitations).
#[test]
fn neo_hookean_disc_converges_on_a_gap_resolving_mesh() {
    for lambda in [1.05, 1.15, 1.25] {
        let d: Design = serde_json::from_str(&format!(
            r#"{{"kind":"bilayer","radius_mm":20,"layers":"paper-vhb",
                "pattern":{{"n_c":10,"gap_rad":0.1,"inner_ratio":0.4}},"lambda":{lambda},
                "material_law":"neo_hookean","mesh":{{"edge_mm":0.87}},
                "solver":{{"contact":{{"auto":false}}}}}}"#
        ))
        .unwrap();
        let sim = simulate(&d, &mut |_| {}).unwrap_or_else(|e| panic!("λ = {lambda}: {e}"));
        let last = &sim.continuation.last;
        assert!(last.residual <= 1e-8 * last.residual_reference || last.residual < 1e-6);
        assert_eq!(sim.inertia.negative, 0, "λ = {lambda}: a minimizer");
        let mesh = &sim.scene.mesh;
        let area = |p: [[f64; 3]; 3]| {
            let u = [p[1][0] - p[0][0], p[1][1] - p[0][1], p[1][2] - p[0][2]];
            let w = [p[2][0] - p[0][0], p[2][1] - p[0][1], p[2][2] - p[0][2]];
            let c = [
                u[1] * w[2] - u[2] * w[1],
                u[2] * w[0] - u[0] * w[2],
                u[0] * w[1] - u[1] * w[0],
            ];
            0.5 * (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt()
        };
        let mut least = f64::INFINITY;
        for (f, tri) in mesh.faces.iter().enumerate() {
            if sim.scene.coverage[f] > 0.0 {
                continue;
            }
            let now = tri.map(|v| [sim.x[3 * v], sim.x[3 * v + 1], sim.x[3 * v + 2]]);
            let rest = tri.map(|v| [mesh.vertices[v][0], mesh.vertices[v][1], 0.0]);
            least = least.min(area(now) / (area(rest) / (lambda * lambda)));
        }
        let m = sim.metrics.as_ref().unwrap();
        eprintln!(
            "λ = {lambda}: H/R = {:.4}, mode k = {}, least bare-face area / rest area = {least:.3}",
            m.height_mm / 20.0,
            m.mode_k
        );
        assert!(
            least > 0.5,
            "λ = {lambda}: a bare face squashed to {least:.3} of its rest area"
        );
        // A minimizer of the contact-free model; whether it passes through itself is reported
        // (brute force agrees); up to λ = 1.15 it does not.
        let crossings = reported_intersections(&sim);
        eprintln!("λ = {lambda}: {crossings} intersecting face pairs");
        if lambda < 1.2 {
            assert_eq!(crossings, 0, "λ = {lambda}");
        }
    }
}
