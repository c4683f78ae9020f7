//! Changes to a design's settings made on top of its file: what `kiri-design simulate`'s
//! options (`--lambda`, `--kappa0`, `--edge-mm`, `--material-law`, `--tol`, `--contact`,
//! `--no-contact`) and the Python package's `simulate(**overrides)` apply, in one place so
//! that both run the same design for the same request.

use super::{Design, MaterialLaw};

/// Overrides of a design's load, mesh, layer law, tolerance and self-contact. Each `None`
/// (or `false`) leaves the design's own setting.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Overrides {
    /// Prestretch λ of a bilayer design.
    pub lambda: Option<f64>,
    /// Natural curvature κ0 (1/mm) of a uniform design.
    pub kappa0: Option<f64>,
    /// Target edge length of the mesh (mm).
    pub edge_mm: Option<f64>,
    /// Layer law by its file name: `"stvk"` or `"neo_hookean"`.
    pub material_law: Option<String>,
    /// Relative Newton tolerance on the gradient norm, in (0, 1).
    pub tol: Option<f64>,
    /// Self-contact on from the start (`solver.contact.enabled`).
    pub contact: bool,
    /// No self-contact at all, not even the automatic re-solve (`solver.contact.auto:
    /// false`).
    pub no_contact: bool,
}

impl Overrides {
    /// Applies the overrides to `design`, in the order of the fields. A request that does not
    /// fit the design (λ for a uniform layer, κ0 for a bilayer, an unknown law, a tolerance
    /// outside (0, 1), contact both on and off) is refused with the message the command line
    /// prints, naming its option. The design is not validated here: call
    /// [`Design::validate`] after.
    pub fn apply(&self, design: &mut Design) -> Result<(), String> {
        if self.contact && self.no_contact {
            return Err("--contact and --no-contact exclude each other".into());
        }
        if let Some(l) = self.lambda {
            if !matches!(design, Design::Bilayer(_)) {
                return Err(
                    "--lambda applies to bilayer designs; this design is a uniform \
                            layer (use --kappa0)"
                        .into(),
                );
            }
            design.set_param(l);
        }
        if let Some(k) = self.kappa0 {
            if !matches!(design, Design::Uniform(_)) {
                return Err(
                    "--kappa0 applies to uniform designs; this design is a bilayer (use --lambda)"
                        .into(),
                );
            }
            design.set_param(k);
        }
        if let Some(h) = self.edge_mm {
            design.mesh_mut().edge_mm = h;
        }
        if let Some(law) = &self.material_law {
            let law: MaterialLaw = serde_json::from_value(serde_json::Value::String(law.clone()))
                .map_err(|e| e.to_string())?;
            design.set_material_law(law);
        }
        if let Some(t) = self.tol {
            if !(t.is_finite() && t > 0.0 && t < 1.0) {
                return Err(format!("--tol must lie in (0, 1) (got {t})"));
            }
            design.solver_mut().newton.rel_tol = t;
        }
        if self.contact {
            design.solver_mut().contact.enabled = true;
        }
        if self.no_contact {
            let c = &mut design.solver_mut().contact;
            c.enabled = false;
            c.auto = false;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bilayer() -> Design {
        serde_json::from_str(
            r#"{"kind":"bilayer","radius_mm":20,"layers":"paper-vhb","lambda":1.1}"#,
        )
        .unwrap()
    }

    #[test]
    fn applies_in_order_and_refuses_mismatches() {
        let mut d = bilayer();
        let o = Overrides {
            lambda: Some(1.05),
            edge_mm: Some(2.0),
            material_law: Some("stvk".into()),
            tol: Some(1e-9),
            no_contact: true,
            ..Default::default()
        };
        o.apply(&mut d).unwrap();
        assert_eq!(d.param(), 1.05);
        assert_eq!(d.mesh().edge_mm, 2.0);
        assert_eq!(d.material_law(), MaterialLaw::Stvk);
        assert_eq!(d.solver().newton.rel_tol, 1e-9);
        assert!(!d.solver().contact.auto && !d.solver().contact.enabled);

        let k = Overrides {
            kappa0: Some(0.1),
            ..Default::default()
        };
        assert!(k
            .apply(&mut bilayer())
            .unwrap_err()
            .starts_with("--kappa0 applies"));
        let t = Overrides {
            tol: Some(2.0),
            ..Default::default()
        };
        assert_eq!(
            t.apply(&mut bilayer()).unwrap_err(),
            "--tol must lie in (0, 1) (got 2)"
        );
        let m = Overrides {
            material_law: Some("rubber".into()),
            ..Default::default()
        };
        assert!(m.apply(&mut bilayer()).unwrap_err().contains("rubber"));
    }
}
