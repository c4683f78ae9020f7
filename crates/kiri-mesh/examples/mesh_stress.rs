//! Meshes awkward cut layouts (thin petals, tiny inner radius, extreme scales) and prints
//! quality statistics:
//! `cargo run --release -p kiri-mesh --example mesh_stress`.

use kiri_mesh::{disc_mesh, Topology, WedgeCuts};

fn main() {
    let cases = [
        (20.0, 2.0, 6, 0.8, 0.05),
        (20.0, 0.5, 6, 0.8, 0.01),
        (20.0, 1.0, 40, 0.1, 0.5),
        (20.0, 1.0, 3, 1.9, 0.3),
        (20.0, 1.0, 12, 0.05, 0.97),
        (20.0, 2.0, 1, 6.0, 0.2),
        (20.0, 20.0, 2, 1.0, 0.5),
        (1e-3, 1e-4, 8, 0.3, 0.4),
        (1e4, 200.0, 8, 0.3, 0.4),
        (20.0, 1.0, 40, 0.13, 0.3),
        (20.0, 1.0, 8, 0.026, 0.3),
        (20.0, 1.0, 8, 0.026, 0.02),
        (20.0, 0.45, 24, 0.15, 0.1),
        (20.0, 1.0, 8, 0.3, 1e-6),
        (20.0, 1.0, 8, 0.3, 1e-12),
        (20.0, 1.0, 40, 0.13, 1e-9),
        (20.0, 1.0, 8, 0.3, 1e-200),
    ];
    for (r, h, count, gap, rho) in cases {
        let cuts = WedgeCuts {
            count,
            gap_rad: gap,
            inner_ratio: rho,
            phase_rad: 0.3,
        };
        match disc_mesh(r, h, Some(&cuts)) {
            Ok(d) => {
                let topo = Topology::new(&d.mesh).expect("topology");
                let exact = std::f64::consts::PI * r * r * (1.0 - cuts.cut_fraction());
                println!(
                    "R={r} h={h} n={count} g={gap} rho={rho}: faces={} mean/h={:.3} min_angle={:.1}° top_area/exact={:.5}",
                    d.mesh.faces.len(),
                    topo.mean_edge_length(&d.mesh) / h,
                    d.mesh.min_angle_deg(),
                    d.top_area() / exact
                );
            }
            Err(e) => println!("R={r} h={h} n={count} g={gap} rho={rho}: error {e}"),
        }
    }
}
