//! Benchmark figure (not a timed test; run with `--ignored --nocapture`): the alignment of
//! the paper disc at edge 1 mm (λ = 1.15) to `targets/hemisphere.obj` against one coarse
//! forward solve, cold (four principal-axis starts) and warm (from the previous alignment, as
//! in an optimizer loop), plus the Gauss–Newton correspondences and the self-intersection
//! check.

use std::time::Instant;

use kiri_adjoint::TargetDistance;
use kiri_mesh::{self_intersections, TargetSurface};
use kiri_shell::design::Design;
use kiri_shell::forward::simulate;

#[test]
#[ignore = "benchmark figure; run with --ignored --nocapture"]
fn alignment_versus_one_coarse_solve() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut design = Design::load(&root.join("targets/designs/paper-kirigami.json")).unwrap();
    design.mesh_mut().edge_mm = 1.0;
    design.set_param(1.15);
    let t = Instant::now();
    let target = TargetSurface::load_obj(&root.join("targets/hemisphere.obj")).unwrap();
    let j = TargetDistance::new(target).unwrap();
    let t_index = t.elapsed().as_secs_f64();
    let sim = simulate(&design, &mut |_| {}).unwrap();
    let (faces, nv) = (&sim.scene.mesh.faces, sim.scene.mesh.vertices.len());
    let reps = 5;
    let t = Instant::now();
    let mut cold = j.align(&sim.x, faces, nv);
    for _ in 1..reps {
        cold = j.align(&sim.x, faces, nv);
    }
    let t_cold = t.elapsed().as_secs_f64() / reps as f64;
    // Warm start from the alignment of a nearby state (the λ = 1.15 state moved 0.1 mm).
    let moved: Vec<f64> = sim
        .x
        .iter()
        .enumerate()
        .map(|(i, v)| {
            if i < 3 * nv && i % 3 == 2 {
                v * 1.02
            } else {
                *v
            }
        })
        .collect();
    let t = Instant::now();
    let mut warm = j.align_from(&moved, faces, nv, Some(&cold));
    for _ in 1..reps {
        warm = j.align_from(&moved, faces, nv, Some(&cold));
    }
    let t_warm = t.elapsed().as_secs_f64() / reps as f64;
    let t = Instant::now();
    let c = j.correspondences(&sim.x, faces, nv, &cold);
    let r = c.residuals();
    let g = c.vjp(&r);
    let t_corr = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let si = self_intersections(&sim.positions(), faces, &sim.scene.mesh.vertices);
    let t_si = t.elapsed().as_secs_f64();
    eprintln!(
        "paper disc, edge 1 mm, λ = 1.15: {} faces, {} vertices; target {} faces",
        faces.len(),
        nv,
        j.target().faces.len()
    );
    eprintln!(
        "one coarse forward solve (simulate wall): {:.3} s",
        sim.wall_s
    );
    eprintln!("target index build (load + BVH): {t_index:.4} s");
    eprintln!(
        "cold alignment (4 starts): {t_cold:.4} s, {} iterations of the best start, converged {}, RMS {:.4} mm, max {:.4} mm",
        cold.iterations, cold.converged, cold.rms_mm, cold.max_mm
    );
    eprintln!(
        "warm alignment (1 start, state moved): {t_warm:.4} s, {} iterations, converged {}, RMS {:.4} mm",
        warm.iterations, warm.converged, warm.rms_mm
    );
    eprintln!(
        "correspondences + residuals + Jᵀr: {t_corr:.4} s ({} residuals, |g| {:.3e})",
        r.len(),
        g.iter().map(|v| v * v).sum::<f64>().sqrt()
    );
    eprintln!(
        "self-intersection check: {t_si:.4} s, {} pairs, clearance {:?} mm",
        si.intersecting_pairs, si.min_clearance_mm
    );
    eprintln!(
        "warm alignment / coarse solve: {:.1}%",
        100.0 * t_warm / sim.wall_s
    );
    assert!(cold.converged && warm.converged);
}
