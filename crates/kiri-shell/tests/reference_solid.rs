//! The axisymmetric finite-strain solid (`reference_solid`) against closed forms, itself
//! under refinement, and the axisymmetric shell against it.
//!
//! `cargo test -p kiri-shell --release --test reference_solid -- --nocapture` prints the
//! figures docs/verification.md quotes.

use kiri_shell::analysis::prestretched_bilayer_curvature;
use kiri_shell::design::{paper_vhb, Design, MaterialLaw};
use kiri_shell::reduced::axisym::Axisym;
use kiri_shell::reference_solid::{paper_disc, richardson_ratio2, SolidLaw};

fn height(law: SolidLaw, radial: usize, per_layer: usize, lambda: f64) -> f64 {
    paper_disc(law, radial, per_layer)
        .solve_path(&[lambda])
        .expect("solid converges")[0]
        .height_mm
}

fn shell_height(law: MaterialLaw, lambda: f64) -> f64 {
    let mut d: Design = serde_json::from_str(&format!(
        r#"{{"kind":"bilayer","radius_mm":20,"layers":"paper-vhb","lambda":{lambda}}}"#
    ))
    .unwrap();
    d.set_material_law(law);
    Axisym::new(&d, 64, 1.0)
        .unwrap()
        .solve()
        .unwrap()
        .height_mm()
}

/// At λ = 1.001 (κR²/h ≈ 0.14) the solid's cup height is Timoshenko's κR²/2 (plate form,
/// mismatch 1 − 1/λ, bottom layer at h_b/λ²) up to the membrane correction
/// (≈ 0.05 (κR²/h)² ≈ 0.1%) and the thick-plate corrections a shell leaves out, of order
/// (h/R)² ≈ 1.1% for h = 2.1 mm, R = 20 mm: the bound is their sum, 1.2%.
#[test]
fn small_prestretch_matches_timoshenko() {
    let lambda = 1.001;
    let (b, t) = paper_vhb();
    let kappa = prestretched_bilayer_curvature(&b, &t, lambda);
    let closed = 0.5 * kappa * 20.0 * 20.0;
    let h = height(SolidLaw::MooneyRivlin, 40, 2, lambda);
    let rel = (h - closed) / closed;
    println!(
        "λ = {lambda}: solid H = {h:.6} mm, κR²/2 = {closed:.6} mm, difference {:.3}%",
        100.0 * rel
    );
    assert!(rel.abs() < 0.012, "{rel}");
}

/// Mesh convergence of the cup height at λ = 1.1 (Mooney–Rivlin) under refinement at a
/// fixed element shape: 20×1, 40×2, 80×4 elements (radial × per layer; elements about as
/// long as they are thick). The observed order lies in [1.5, 5] (Q2 elements: 3 for a
/// nodal displacement on a smooth solution; the bimaterial free-edge corner can lower it),
/// and the finest mesh is within 0.05% of the extrapolated height.
#[test]
fn height_converges_under_refinement() {
    let h: Vec<f64> = [(20, 1), (40, 2), (80, 4)]
        .iter()
        .map(|&(nr, nz)| height(SolidLaw::MooneyRivlin, nr, nz, 1.1))
        .collect();
    let (limit, order) = richardson_ratio2([h[0], h[1], h[2]]).expect("monotone convergence");
    let err = (h[2] - limit).abs() / limit;
    println!(
        "λ = 1.1: H = {h:?} mm; Richardson order {order:.2}, H∞ = {limit:.6} mm, finest mesh off by {err:.1e}"
    );
    assert!((1.5..=5.0).contains(&order), "order {order}");
    assert!(err < 5e-4, "{err}");
}

/// At λ = 1.05 the axisymmetric shell with neo-Hookean layers is within 1.5% of the
/// Mooney–Rivlin solid's cup height; St Venant–Kirchhoff layers are not (the test can
/// tell the laws apart).
#[test]
fn neo_hookean_shell_matches_the_solid() {
    let lambda = 1.05;
    let solid = height(SolidLaw::MooneyRivlin, 40, 2, lambda);
    let nh = shell_height(MaterialLaw::NeoHookean, lambda);
    let stvk = shell_height(MaterialLaw::Stvk, lambda);
    let (e_nh, e_stvk) = ((nh - solid) / solid, (stvk - solid) / solid);
    println!(
        "λ = {lambda}: solid (Mooney–Rivlin) H = {solid:.5} mm; shell neo-Hookean {nh:.5} ({:+.2}%), St Venant–Kirchhoff {stvk:.5} ({:+.2}%)",
        100.0 * e_nh,
        100.0 * e_stvk
    );
    assert!(e_nh.abs() < 0.015, "neo-Hookean {e_nh}");
    assert!(e_stvk.abs() > 0.015, "St Venant–Kirchhoff {e_stvk}");
}
