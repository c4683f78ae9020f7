//! How hard the layers are squeezed: the least `det C` (the squared area ratio of a layer to
//! its own rest state) over faces, layers and heights. It is the validity check of the layer
//! law: St Venant–Kirchhoff's compressive stress peaks at a stretch of 1/√3 (`det C` = 1/3
//! in uniaxial compression) and falls beyond, so a state below that is outside the law's
//! useful range; neo-Hookean energy is continued below `det C` = 0.01
//! ([`crate::design::MaterialLaw::compression_limit`]).

use crate::energy::face_quadratic::mixed_basis;
use crate::energy::layer_law::strain_parts;
use crate::energy::shell::Shell;
use crate::scene::Scene;

/// The least `det C` over every face, every layer present on it and the layer's bottom,
/// middle and top, at state `x` of `shell` (the scene's shell at load `param`); a face
/// collapsed to zero area counts as 0; NaN if no face could be evaluated.
pub fn least_stretch_det(scene: &Scene, shell: &Shell, x: &[f64], param: f64) -> f64 {
    let laws = scene.layer_laws(param);
    let mut least = f64::NAN;
    for f in 0..shell.faces.len() {
        let Ok(s) = shell.face_state(x, f).strains() else {
            least = least.min(0.0);
            continue;
        };
        let Some((basis, _)) = mixed_basis(scene.reference_l2(f)) else {
            continue;
        };
        let (a_part, b_part) = strain_parts(&basis, &s);
        for (law, cut) in &laws {
            if *cut && scene.coverage[f] == 0.0 {
                continue;
            }
            for z in [law.z0, 0.5 * (law.z0 + law.z1), law.z1] {
                let c = law.stretch(&a_part, &b_part, z);
                let det = c[0][0] * c[1][1] - c[0][1] * c[1][0];
                if !(det >= least) {
                    least = det;
                }
            }
        }
    }
    least
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The flat rest state of an uncut bilayer: the unstretched layer sits at `det C` = 1, the
    /// prestretched one (rest metric ā/λ²) at λ⁴; a uniform in-plane scaling by t multiplies
    /// both by t⁴.
    #[test]
    fn flat_states_have_the_closed_form_det() {
        let lam: f64 = 1.2;
        let d: crate::design::Design = serde_json::from_str(&format!(
            r#"{{"kind":"bilayer","radius_mm":5,"layers":"paper-vhb","lambda":{lam},"mesh":{{"edge_mm":1.5}}}}"#
        ))
        .unwrap();
        let scene = Scene::new(&d).unwrap();
        let shell = scene.shell_at(lam).unwrap();
        let mut x = shell.flat_state();
        let least = least_stretch_det(&scene, &shell, &x, lam);
        assert!((least - 1.0).abs() < 1e-12, "{least}");
        let t = 0.7;
        for v in 0..shell.n_vertices() {
            for k in 0..3 {
                x[3 * v + k] *= t;
            }
        }
        let least = least_stretch_det(&scene, &shell, &x, lam);
        assert!((least - t.powi(4)).abs() < 1e-12, "{least}");
    }
}
