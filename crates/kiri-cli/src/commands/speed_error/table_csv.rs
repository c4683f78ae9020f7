//! The speed-vs-error figures as CSV (`speed_vs_error.csv`), one row per run: the numbers
//! behind the report's tables and picture.

use std::fmt::Write as _;

use super::results::CaseResult;

/// Column names, in order.
pub const HEADER: &str = "case,options,model,edge_mm,faces,meridian_elements,dofs,newton_iterations,continuation_steps,wall_s,cpu_s,height_mm,energy_kpa_mm3,height_error_rel,shape_rms_vs_ref_mm,energy_error_rel,target_rms_mm,mode_k,stable,self_intersections,contact,reference,failure";

fn quote(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

fn num(v: f64) -> String {
    if v.is_finite() {
        format!("{v}")
    } else {
        String::new()
    }
}

/// The CSV text of `cases`.
pub fn csv(cases: &[CaseResult]) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "{HEADER}");
    for c in cases {
        for s in &c.series {
            for (i, m) in s.runs.iter().enumerate() {
                let head = format!(
                    "{},{},{},{}",
                    quote(&c.case.short),
                    quote(&s.spec.label),
                    s.spec.model.name(),
                    m.edge_mm
                );
                match (&m.outcome, &s.errors[i]) {
                    (Ok(v), Some(e)) => {
                        let _ = writeln!(
                            out,
                            "{head},{},{},{},{},{},{:.4},{:.4},{},{},{},{},{},{},{},{},{},{},{},",
                            v.faces,
                            v.elements.map(|n| n.to_string()).unwrap_or_default(),
                            v.dofs,
                            v.newton_iterations,
                            v.continuation_steps,
                            v.wall_s,
                            v.cpu_s,
                            num(v.height_mm),
                            num(v.energy),
                            num(e.height_rel),
                            num(e.shape_rms_mm),
                            num(e.energy_rel),
                            v.target_rms_mm.map(num).unwrap_or_default(),
                            v.mode_k.map(|k| k.to_string()).unwrap_or_default(),
                            v.stable,
                            v.self_intersections,
                            v.contact,
                            s.reference == Some(i),
                        );
                    }
                    (Err(e), _) => {
                        let _ = writeln!(out, "{head}{}{}", ",".repeat(19), quote(e));
                    }
                    (Ok(_), None) => {}
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fields_with_commas_or_quotes_are_quoted() {
        assert_eq!(quote("a, b"), "\"a, b\"");
        assert_eq!(quote("say \"x\""), "\"say \"\"x\"\"\"");
        assert_eq!(quote("plain"), "plain");
        assert_eq!(HEADER.split(',').count(), 23);
    }
}
