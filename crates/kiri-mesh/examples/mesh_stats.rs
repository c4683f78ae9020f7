//! Prints size-calibration statistics of disc meshes: `cargo run --release -p kiri-mesh --example mesh_stats`.

use std::time::Instant;

use kiri_mesh::{disc_mesh, Topology, WedgeCuts};

fn main() {
    let cuts = WedgeCuts {
        count: 8,
        gap_rad: 0.3,
        inner_ratio: 0.4,
        phase_rad: 0.0,
    };
    for with_cuts in [false, true] {
        for edge in [2.0, 1.0, 0.6, 0.45, 0.4] {
            let t = Instant::now();
            let d = disc_mesh(20.0, edge, with_cuts.then_some(&cuts)).expect("mesh");
            let dt = t.elapsed();
            let topo = Topology::new(&d.mesh).expect("topology");
            let mean = topo.mean_edge_length(&d.mesh);
            println!(
                "cuts={with_cuts:5} edge={edge:5.2} faces={:7} vertices={:6} mean_edge={mean:.4} ratio={:.3} min_angle={:.1}° time={:.1} ms",
                d.mesh.faces.len(),
                d.mesh.vertices.len(),
                mean / edge,
                d.mesh.min_angle_deg(),
                dt.as_secs_f64() * 1e3
            );
        }
    }
}
