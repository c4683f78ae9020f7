//! How big a design's mesh will be, before meshing it: faces and peak memory estimated from
//! the domain's area and the edge length, a warning for large meshes and a refusal for
//! meshes this machine's memory cannot hold (what `kiri-design` and the Python package
//! check before any work).

use super::{Design, Domain};

/// Faces of the unstructured mesh per mm² of domain, times the edge length squared: an
/// equilateral mesh has 4/√3 ≈ 2.31; the mesher's measured meshes have 6% more (uniform
/// disc R = 20 mm: 1004 / 4066 / 8035 faces at 1.75 / 0.87 / 0.62 mm, the paper disc with
/// gaps 7858 at 0.62 mm; `results/forward_benchmark.md`).
const FACES_PER_AREA_TIMES_EDGE2: f64 = 2.45;

/// Peak resident memory per face (bytes), with a margin: measured 8.9 kB at 34141 faces
/// and 9.3 kB at 136802 faces (`/usr/bin/time -v kiri-design simulate --design
/// targets/designs/uniform-disc.json --edge-mm 0.3`, then 0.15): the sparse factor's fill
/// grows slowly with the mesh.
const BYTES_PER_FACE: f64 = 10.0e3;

/// Meshes with at least this many faces get a warning (about 1 GB, a minute or more per
/// solve on one core).
pub const WARN_FACES: usize = 100_000;

/// Fraction of the machine's available memory a run may be estimated to need.
const MEMORY_FRACTION: f64 = 0.8;

/// The estimated size of a design's mesh.
#[derive(Clone, Copy, Debug)]
pub struct SizeEstimate {
    /// Faces of the finest mesh.
    pub faces: usize,
    /// Peak memory (bytes).
    pub bytes: f64,
}

/// Estimates the mesh size of `design` at its `mesh.edge_mm`.
pub fn estimate(design: &Design) -> SizeEstimate {
    let area = match design {
        Design::Bilayer(b) => std::f64::consts::PI * b.radius_mm * b.radius_mm,
        Design::Uniform(u) => match u.domain {
            Domain::Disc { radius_mm } => std::f64::consts::PI * radius_mm * radius_mm,
            Domain::Strip {
                length_mm,
                width_mm,
            } => length_mm * width_mm,
        },
    };
    let edge = design.mesh().edge_mm;
    let faces = FACES_PER_AREA_TIMES_EDGE2 * area / (edge * edge);
    SizeEstimate {
        faces: faces.min(usize::MAX as f64) as usize,
        bytes: faces * BYTES_PER_FACE,
    }
}

/// Available memory of this machine (bytes; `MemAvailable` of /proc/meminfo), if known.
fn available_memory() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024.0)
}

/// Checks the mesh size of `design` before any work: refuses (naming `--edge-mm` and the
/// override flag) a mesh estimated to need more than 80% of this machine's available memory
/// unless `allow_large`, and returns the estimate.
pub fn check_size(design: &Design, allow_large: bool) -> Result<SizeEstimate, String> {
    let e = estimate(design);
    let gb = e.bytes / 1e9;
    let edge = design.mesh().edge_mm;
    if let Some(avail) = available_memory() {
        if e.bytes > MEMORY_FRACTION * avail && !allow_large {
            return Err(format!(
                "mesh too large for this machine: edge {edge} mm gives about {} faces and needs \
                 about {gb:.1} GB, more than 80% of the {:.1} GB of memory available; use a \
                 larger --edge-mm (or mesh.edge_mm in the design), or pass \
                 --allow-large-mesh to run anyway",
                e.faces,
                avail / 1e9
            ));
        }
    }
    Ok(e)
}

/// The warning for a mesh of at least [`WARN_FACES`] faces (none below).
pub fn large_mesh_warning(design: &Design, e: &SizeEstimate) -> Option<String> {
    (e.faces >= WARN_FACES).then(|| {
        format!(
            "warning: large mesh: edge {} mm gives about {} faces, about {:.1} GB of \
             memory and minutes per solve; a larger --edge-mm is faster",
            design.mesh().edge_mm,
            e.faces,
            e.bytes / 1e9
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The estimate is within 10% of the faces the mesher makes for a disc with gaps and for
    /// a strip, and scales as 1/edge².
    #[test]
    fn face_estimate_matches_the_mesher() {
        for json in [
            r#"{"kind":"bilayer","radius_mm":20,"layers":"paper-vhb","lambda":1.1,
                "pattern":{"n_c":10,"gap_rad":0.1,"inner_ratio":0.4},"mesh":{"edge_mm":1.0}}"#,
            r#"{"kind":"uniform","domain":{"strip":{"length_mm":30,"width_mm":6}},
                "layer":{"thickness_mm":1,"youngs_kpa":300,"poisson":0.45},
                "kappa0_per_mm":0.01,"mesh":{"edge_mm":0.5}}"#,
        ] {
            let d: Design = serde_json::from_str(json).unwrap();
            let scene = crate::scene::Scene::new(&d).unwrap();
            let faces = scene.mesh.faces.len() as f64;
            let est = estimate(&d).faces as f64;
            assert!((est / faces - 1.0).abs() < 0.1, "{est} vs {faces}");
            let mut half = d.clone();
            half.mesh_mut().edge_mm *= 0.5;
            let ratio = estimate(&half).faces as f64 / est;
            assert!((ratio - 4.0).abs() < 1e-3, "{ratio}");
        }
    }
}
