//! Issue 21, defect 5: `simulate` writes its shape in the canonical frame (docs/formats.md),
//! not in the solver's pin frame, where this state's rim plane was tilted by about 30°.

use kiri_design_e2e::{read_vtk_shape, root, run, scratch_dir};

type V3 = [f64; 3];

fn sub(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn cross(a: V3, b: V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// The paper's kirigami disc at λ = 1.1 on a 1.5 mm mesh (a two-lobed k = 2 state), from
/// `shape.vtk`: the rim's best-fit plane is horizontal, the apex above it, the centre of mass
/// at the origin; `position − displacement_mm` is a rigid copy of the flat sheet (all
/// coplanar), so the displacement holds no rigid motion; `shape.obj` has the same points.
#[test]
fn simulate_writes_the_canonical_frame() {
    let out = scratch_dir("canonical_frame");
    let design = root().join("targets/designs/paper-kirigami.json");
    let o = run(&[
        "simulate",
        "--design",
        design.to_str().unwrap(),
        "--lambda",
        "1.1",
        "--edge-mm",
        "1.5",
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = read_vtk_shape(&out.join("shape.vtk"));
    let n = s.points.len();
    assert_eq!(s.displacement.len(), n);
    // Rim: vertices on edges of one face.
    let mut count = std::collections::HashMap::new();
    for f in &s.faces {
        for j in 0..3 {
            let (a, b) = (f[j].min(f[(j + 1) % 3]), f[j].max(f[(j + 1) % 3]));
            *count.entry((a, b)).or_insert(0) += 1;
        }
    }
    let mut rim: Vec<usize> = count
        .iter()
        .filter(|(_, &c)| c == 1)
        .flat_map(|(&(a, b), _)| [a, b])
        .collect();
    rim.sort_unstable();
    rim.dedup();
    let m = rim.len() as f64;
    let mean = |k: usize| rim.iter().map(|&i| s.points[i][k]).sum::<f64>() / m;
    let (mx, my, mz) = (mean(0), mean(1), mean(2));
    let cov = |a: usize, ma: f64, b: usize, mb: f64| {
        rim.iter()
            .map(|&i| (s.points[i][a] - ma) * (s.points[i][b] - mb))
            .sum::<f64>()
            / m
    };
    // A plane's normal is z exactly when z is uncorrelated with x and y over its points;
    // a tilt θ gives cov(x, z) ≈ θ·(cov(x, x) − cov(z, z)). Points are written to 1e-9 mm.
    let cxx = cov(0, mx, 0, mx);
    assert!(cov(0, mx, 2, mz).abs() < 1e-6 * cxx, "rim tilted: x–z");
    assert!(cov(1, my, 2, mz).abs() < 1e-6 * cxx, "rim tilted: y–z");
    // The flat sheet placed rigidly: coplanar (to the print precision).
    let flat: Vec<V3> = (0..n)
        .map(|i| sub(s.points[i], s.displacement[i]))
        .collect();
    let far = (0..n)
        .max_by(|&a, &b| {
            let d = |i: usize| dot(sub(flat[i], flat[0]), sub(flat[i], flat[0]));
            d(a).total_cmp(&d(b))
        })
        .unwrap();
    let u = sub(flat[far], flat[0]);
    let third = (0..n)
        .max_by(|&a, &b| {
            let c = |i: usize| {
                let w = cross(u, sub(flat[i], flat[0]));
                dot(w, w)
            };
            c(a).total_cmp(&c(b))
        })
        .unwrap();
    let normal = cross(u, sub(flat[third], flat[0]));
    let normal_len = dot(normal, normal).sqrt();
    for p in &flat {
        let off = dot(sub(*p, flat[0]), normal) / normal_len;
        assert!(off.abs() < 1e-6, "placed flat sheet not planar: {off}");
    }
    // Centre of mass (weights: a third of each face's flat area per corner) at the origin,
    // and the flat sheet's centre of mass there too (zero mean displacement).
    let mut w = vec![0.0; n];
    for f in &s.faces {
        let c = cross(sub(flat[f[1]], flat[f[0]]), sub(flat[f[2]], flat[f[0]]));
        for &i in f {
            w[i] += dot(c, c).sqrt() / 6.0;
        }
    }
    let total: f64 = w.iter().sum();
    for k in 0..3 {
        let c = (0..n).map(|i| w[i] * s.points[i][k]).sum::<f64>() / total;
        let d = (0..n).map(|i| w[i] * s.displacement[i][k]).sum::<f64>() / total;
        assert!(c.abs() < 1e-6, "centre of mass {k}: {c}");
        assert!(d.abs() < 1e-6, "mean displacement {k}: {d}");
    }
    // Apex up: the centre of the flat sheet (the vertex nearest its centre of mass) sits
    // well above the rim plane, so the cap opens toward −z.
    let apex = (0..n)
        .min_by(|&a, &b| dot(flat[a], flat[a]).total_cmp(&dot(flat[b], flat[b])))
        .unwrap();
    assert!(s.points[apex][2] > mz + 1.0, "apex not above the rim");
    // shape.obj carries the same points.
    let obj = std::fs::read_to_string(out.join("shape.obj")).unwrap();
    let first = obj.lines().find(|l| l.starts_with("v ")).unwrap();
    let p: Vec<f64> = first[2..]
        .split_whitespace()
        .map(|t| t.parse().unwrap())
        .collect();
    assert!((0..3).all(|k| (p[k] - s.points[0][k]).abs() < 1e-9));
}
