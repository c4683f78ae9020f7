//! Writing generated meshes to OBJ and VTK.

use kiri_mesh::{disc_mesh, write_obj, write_vtk, WedgeCuts};

#[test]
fn disc_to_obj_and_vtk() {
    let cuts = WedgeCuts {
        count: 6,
        gap_rad: 0.4,
        inner_ratio: 0.3,
        phase_rad: 0.0,
    };
    let d = disc_mesh(20.0, 2.0, Some(&cuts)).unwrap();
    let pos = d.mesh.positions_3d();
    let (nv, nf) = (pos.len(), d.mesh.faces.len());
    let dir = std::env::temp_dir().join(format!("kiri-mesh-io-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();

    let obj = dir.join("disc.obj");
    write_obj(&obj, &pos, &d.mesh.faces).unwrap();
    let text = std::fs::read_to_string(&obj).unwrap();
    assert_eq!(text.lines().filter(|l| l.starts_with("v ")).count(), nv);
    let faces: Vec<[usize; 3]> = text
        .lines()
        .filter(|l| l.starts_with("f "))
        .map(|l| {
            let v: Vec<usize> = l[2..].split(' ').map(|x| x.parse().unwrap()).collect();
            [v[0] - 1, v[1] - 1, v[2] - 1]
        })
        .collect();
    assert_eq!(faces, d.mesh.faces);

    let vtk = dir.join("disc.vtk");
    let disp: Vec<[f64; 3]> = pos.iter().map(|p| [0.0, 0.0, 0.01 * p[0]]).collect();
    write_vtk(
        &vtk,
        "disc",
        &pos,
        &d.mesh.faces,
        &[("top_coverage", &d.top_coverage)],
        &[("displacement", &disp)],
    )
    .unwrap();
    let text = std::fs::read_to_string(&vtk).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], "# vtk DataFile Version 3.0");
    assert_eq!(lines[2], "ASCII");
    assert_eq!(lines[3], "DATASET POLYDATA");
    assert_eq!(lines[4], format!("POINTS {nv} double"));
    assert_eq!(lines[5 + nv], format!("POLYGONS {nf} {}", 4 * nf));
    assert_eq!(lines[6 + nv + nf], format!("CELL_DATA {nf}"));
    assert_eq!(lines[7 + nv + nf], "SCALARS top_coverage double 1");
    let pd = 9 + nv + 2 * nf;
    assert_eq!(lines[pd], format!("POINT_DATA {nv}"));
    assert_eq!(lines[pd + 1], "VECTORS displacement double");
    assert_eq!(lines.len(), pd + 2 + nv);
    let cov: Vec<f64> = lines[9 + nv + nf..9 + nv + 2 * nf]
        .iter()
        .map(|l| l.parse().unwrap())
        .collect();
    assert_eq!(cov, d.top_coverage);

    // No temporary files left behind.
    let mut names: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    assert_eq!(names, vec!["disc.obj", "disc.vtk"]);
    std::fs::remove_dir_all(&dir).unwrap();
}
