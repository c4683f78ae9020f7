//! The axisymmetric model against the full shell where both apply: the uncut paper disc on
//! its axisymmetric branch, and the loss of axisymmetry (k = 2) of the uncut disc.

use kiri_shell::design::Design;
use kiri_shell::forward::simulate;
use kiri_shell::reduced::axisym::Axisym;
use kiri_shell::reduced::fourier::critical_load;
use kiri_shell::reduced::select::AXISYM_ELEMENTS;

fn paper_uncut(lambda: f64, edge: f64) -> Design {
    serde_json::from_str(&format!(
        r#"{{"kind":"bilayer","radius_mm":20,"layers":"paper-vhb","lambda":{lambda},
            "mesh":{{"edge_mm":{edge}}}}}"#
    ))
    .unwrap()
}

/// Uncut paper-vhb disc (R = 20 mm, neo-Hookean, exact prestrain) at λ = 1.02, below its
/// k = 2 bifurcation: the full shell on a 0.7 mm mesh (6302 faces) and the axisymmetric
/// model (32 elements) agree on the centre height within 0.5% and on the energy within
/// 0.1% (both discretize the same continuum energy; the full mesh's error is ~0.02% here).
#[test]
fn axisymmetric_height_matches_the_full_disc() {
    let d = paper_uncut(1.02, 0.7);
    let t = std::time::Instant::now();
    let axi = Axisym::new(&d, AXISYM_ELEMENTS, 1.0)
        .unwrap()
        .solve()
        .unwrap();
    let t_axi = t.elapsed().as_secs_f64();
    let full = simulate(&d, &mut |_| {}).unwrap();
    let s = full.summary();
    let (hf, ha) = (s.height_mm.unwrap(), axi.height_mm());
    let (ef, ea) = (s.energy, axi.energy);
    println!(
        "H full {hf:.6} mm ({} faces, {:.2} s), axisym {ha:.6} mm ({t_axi:.3} s): {:.4}%; \
         energy {ef:.5} vs {ea:.5}: {:.4}%",
        s.faces,
        s.wall_s,
        100.0 * (ha / hf - 1.0),
        100.0 * (ea / ef - 1.0)
    );
    assert!(s.stable && axi.axisym_stable);
    assert!((ha / hf - 1.0).abs() < 5e-3, "{ha} vs {hf}");
    assert!((ea / ef - 1.0).abs() < 1e-3, "{ea} vs {ef}");
}

/// The uncut disc loses axisymmetry to k = 2: the Fourier-harmonic stability of the
/// axisymmetric model puts it at λ_c within 1e-3 of the full shell's eigenvalue search
/// (`kiri-design critical --design targets/designs/paper-uncut.json --param lambda
/// --edge-mm 0.7 --step 0.005 --max 1.05`: λ_c = 1.03284, k = 2, 6302 faces; 1.03280 on
/// 1.0 mm), and no harmonic k = 3..6 goes first.
#[test]
fn fourier_stability_finds_the_full_disc_bifurcation() {
    let d = paper_uncut(1.02, 1.0);
    let m = Axisym::new(&d, AXISYM_ELEMENTS, 1.0).unwrap();
    let c2 = critical_load(&m, 2, 1.1, 0.005, 1e-6).expect("bifurcates below 1.1");
    println!("axisym + Fourier: lambda_c(k = 2) = {c2:.5}");
    for k in 3..=6 {
        if let Some(ck) = critical_load(&m, k, 1.1, 0.005, 1e-4) {
            assert!(ck > c2, "k = {k} at {ck} before k = 2 at {c2}");
        }
    }
    assert!((c2 - 1.03284).abs() < 1e-3, "{c2}");
}
