//! The report's checks of a placement beyond its design model: nominal
//! against validated J (spillover, unstable loops marked) and the spread of
//! J over the sampled plants, with the nominally and the robustly best
//! placements named when they differ.

use std::fmt::Write as _;

use quell_study::results::{placement_label, sig3, EvaluatedPlacement};
use quell_study::StudyResults;

use crate::svg::escape;

/// Placements listed at most.
const ROWS: usize = 20;

/// The placements to list, best first, then the infeasible ones whose
/// reason starts with `prefix` (they are the check's failures).
fn rows<'a>(
    results: &'a StudyResults,
    prefix: &str,
) -> (Vec<&'a EvaluatedPlacement>, Vec<&'a EvaluatedPlacement>) {
    let mut ok: Vec<&EvaluatedPlacement> = results
        .evaluated
        .iter()
        .filter(|e| e.cost.is_some())
        .collect();
    ok.sort_by(|a, b| results.by_rank(a, b));
    ok.truncate(ROWS);
    let failed = results
        .evaluated
        .iter()
        .filter(|e| e.error.as_deref().is_some_and(|r| r.starts_with(prefix)))
        .take(ROWS)
        .collect();
    (ok, failed)
}

fn num(v: Option<f64>) -> String {
    v.map_or("–".to_string(), sig3)
}

/// Nominal against validated J per placement; `None` without `validation`.
pub fn validation(results: &StudyResults) -> Option<String> {
    let modes = results.config.validation.as_ref()?;
    let (ok, failed) = rows(results, "spillover");
    let mut out = format!(
        "<p>Each controller, designed on the kept modes, run on the structure with {} modes: the actuators drive every mode, the sensors see every one.</p>\n<table class=\"validation\">\n<tr><th>placement</th><th>nominal J</th><th>validated J</th><th>ρ (validation)</th><th>residual share</th><th></th></tr>\n",
        escape(&serde_json::to_string(&modes.modes).unwrap_or_default())
    );
    for e in ok {
        let Some(v) = e.validation else { continue };
        let _ = writeln!(
            out,
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>{:.6}</td><td>{}</td><td>{}</td></tr>",
            placement_label(&e.locations),
            num(e.nominal_cost),
            num(v.cost),
            v.spectral_radius,
            v.residual_share
                .map_or("–".into(), |s| format!("{:.1} %", 100.0 * s)),
            if v.stable {
                ""
            } else {
                "<strong>unstable</strong>"
            }
        );
    }
    for e in failed {
        let _ = writeln!(
            out,
            "<tr><td>{}</td><td colspan=\"4\">{}</td><td><strong>unstable</strong></td></tr>",
            placement_label(&e.locations),
            escape(e.error.as_deref().unwrap_or_default())
        );
    }
    out.push_str("</table>\n");
    Some(out)
}

/// The spread of J over the samples per placement, and the nominally and
/// robustly best; `None` without `uncertainty`.
pub fn robustness(results: &StudyResults) -> Option<String> {
    let drawn = results.uncertainty.as_ref()?.drawn.len();
    let (ok, failed) = rows(results, "robust");
    let mut out = format!("<p>The nominal controller of each placement on {drawn} sampled plants (the same for every placement).</p>\n");
    if let Some(robust) = &results.config.robust {
        let nominal_best = results
            .evaluated
            .iter()
            .filter(|e| e.robust.is_some())
            .min_by(|a, b| {
                let j = |e: &EvaluatedPlacement| e.robust.map_or(f64::INFINITY, |r| r.nominal);
                j(a).total_cmp(&j(b))
            });
        let best = results.best.as_ref();
        let statistic = escape(&serde_json::to_string(robust).unwrap_or_default());
        match (nominal_best, best) {
            (Some(n), Some(b)) if n.locations != b.locations => {
                let _ = writeln!(
                    out,
                    "<p>Best nominally: <strong>{}</strong>; best robustly ({statistic}): <strong>{}</strong>. They differ.</p>",
                    placement_label(&n.locations),
                    placement_label(&b.locations)
                );
            }
            (_, Some(b)) => {
                let _ = writeln!(
                    out,
                    "<p>Best nominally and robustly ({statistic}): <strong>{}</strong>.</p>",
                    placement_label(&b.locations)
                );
            }
            _ => {}
        }
    }
    out.push_str("<table class=\"robust\">\n<tr><th>placement</th><th>nominal</th><th>mean</th><th>worst</th><th>90 % quantile</th><th>stable</th></tr>\n");
    for e in ok {
        let Some(r) = e.robust else { continue };
        let _ = writeln!(
            out,
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{:.0} %</td></tr>",
            placement_label(&e.locations),
            sig3(r.nominal),
            num(r.mean),
            r.worst
                .map_or("<strong>unstable sample</strong>".into(), sig3),
            num(r.quantile_90),
            100.0 * r.stable_fraction
        );
    }
    for e in failed {
        let _ = writeln!(
            out,
            "<tr><td>{}</td><td colspan=\"5\">{}</td></tr>",
            placement_label(&e.locations),
            escape(e.error.as_deref().unwrap_or_default())
        );
    }
    out.push_str("</table>\n");
    Some(out)
}
