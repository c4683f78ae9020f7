//! "Which mesh for which accuracy": the coarsest mesh of a series whose error, and that of
//! every finer mesh, is within a bound.

use super::results::{solved, SeriesResult};

/// Which error a bound applies to.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Measure {
    /// RMS shape distance to the reference over the disc radius (dimensionless).
    ShapeOverRadius,
    /// Relative cup-height error (dimensionless).
    Height,
}

/// The pick for one bound.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Pick {
    /// The coarsest such mesh: its index into the series' runs.
    Mesh(usize),
    /// No mesh coarser than the reference meets the bound.
    OnlyReference,
}

/// The coarsest run of `s` such that it and every finer run up to the reference converged
/// with `measure` ≤ `bound`; `radius_mm` scales the shape distance. `None` if the series has
/// no reference.
pub fn coarsest_within(
    s: &SeriesResult,
    measure: Measure,
    bound: f64,
    radius_mm: f64,
) -> Option<Pick> {
    let reference = s.reference?;
    let mut pick = Pick::OnlyReference;
    for i in (0..reference).rev() {
        let ok = match (&s.errors[i], solved(&s.runs[i])) {
            (Some(e), Some(_)) => {
                let v = match measure {
                    Measure::ShapeOverRadius => e.shape_rms_mm / radius_mm,
                    Measure::Height => e.height_rel,
                };
                v <= bound
            }
            _ => false,
        };
        if !ok {
            break;
        }
        pick = Pick::Mesh(i);
    }
    Some(pick)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::commands::speed_error::cases::SeriesSpec;
    use crate::commands::speed_error::measure::{Errors, MeshRun, Solved};
    use kiri_mesh::TargetSurface;

    fn run(edge_mm: f64, ok: bool) -> MeshRun {
        MeshRun {
            edge_mm,
            outcome: if ok {
                Ok(Solved {
                    faces: 1,
                    elements: None,
                    dofs: 1,
                    newton_iterations: 1,
                    continuation_steps: 1,
                    wall_s: 1.0,
                    cpu_s: 1.0,
                    height_mm: 1.0,
                    energy: 1.0,
                    stable: true,
                    mode_k: Some(0),
                    self_intersections: 0,
                    contact: false,
                    shape: TargetSurface {
                        vertices: vec![],
                        faces: vec![],
                    },
                    target_rms_mm: None,
                })
            } else {
                Err("failed".into())
            },
        }
    }

    fn series(shape: &[f64], ok: &[bool]) -> SeriesResult {
        let design: kiri_shell::design::Design = serde_json::from_str(
            r#"{"kind":"bilayer","radius_mm":20,"layers":"paper-vhb","lambda":1.1}"#,
        )
        .unwrap();
        let runs: Vec<MeshRun> = ok.iter().map(|&o| run(1.0, o)).collect();
        let errors = shape
            .iter()
            .zip(ok)
            .map(|(&s, &o)| {
                o.then_some(Errors {
                    height_rel: s,
                    shape_rms_mm: s,
                    energy_rel: s,
                })
            })
            .collect();
        SeriesResult {
            spec: SeriesSpec {
                label: "x".into(),
                design,
                model: crate::commands::speed_error::cases::SeriesModel::Full,
            },
            reference: ok.iter().rposition(|&o| o),
            runs,
            errors,
        }
    }

    #[test]
    fn picks_the_coarsest_mesh_from_which_every_finer_one_is_within_the_bound() {
        // Errors 0.5, 0.05, 0.2, 0.01, 0 (reference): the 0.05 mesh is within 0.1 but the
        // finer 0.2 is not, so the pick for 0.1 is the 0.01 mesh.
        let s = series(&[0.5, 0.05, 0.2, 0.01, 0.0], &[true; 5]);
        let m = Measure::ShapeOverRadius;
        assert_eq!(coarsest_within(&s, m, 0.1, 1.0), Some(Pick::Mesh(3)));
        assert_eq!(coarsest_within(&s, m, 0.3, 1.0), Some(Pick::Mesh(1)));
        assert_eq!(coarsest_within(&s, m, 1.0, 1.0), Some(Pick::Mesh(0)));
        assert_eq!(coarsest_within(&s, m, 1e-3, 1.0), Some(Pick::OnlyReference));
        // The radius scales the shape distance.
        assert_eq!(coarsest_within(&s, m, 0.1, 4.0), Some(Pick::Mesh(1)));
        // A failed mesh in between stops the walk.
        let s = series(&[0.01, 0.01, 0.0, 0.0], &[true, false, true, true]);
        assert_eq!(
            coarsest_within(&s, Measure::Height, 0.1, 1.0),
            Some(Pick::Mesh(2))
        );
        let s = series(&[0.0], &[false]);
        assert_eq!(coarsest_within(&s, m, 0.1, 1.0), None);
    }
}
