//! What the beam and the plate drawings share: J per candidate site, its
//! colours and their legend, the page and its text.

use std::fmt::Write as _;

use quell_study::results::sig3;
use quell_study::StudyResults;

use super::scale::{nice_ticks, viridis, Scale};
use crate::svg::{escape, hex, FONT};

/// Sites that are infeasible or were not evaluated.
pub(super) const GREY: &str = "#bdbdbd";

/// J per candidate site: the site's location and J of the best (in the
/// criterion's sense) feasible evaluated placement that contains it; `None` if no evaluated
/// placement containing it is feasible (or none was evaluated). With one
/// actuator this is the J of the placement at the site itself. In the
/// order of `candidates`, the study's resolved `actuators.candidates`
/// ([`Validated::candidates`](quell_study::config::Validated::candidates)).
pub fn site_costs(results: &StudyResults, candidates: &[usize]) -> Vec<(usize, Option<f64>)> {
    candidates
        .iter()
        .map(|&site| {
            let best = results
                .evaluated
                .iter()
                .filter(|e| e.locations.contains(&site))
                .filter_map(|e| e.cost)
                .filter(|c| c.is_finite())
                .fold(None, |acc: Option<f64>, c| {
                    // The best in the criterion's sense.
                    let better = |a: f64| {
                        if results.maximises() {
                            a.max(c)
                        } else {
                            a.min(c)
                        }
                    };
                    Some(acc.map_or(c, better))
                });
            (site, best)
        })
        .collect()
}

/// One `<text>` line; `extra` is raw attributes, `body` is escaped.
pub(super) fn text(
    out: &mut String,
    x: f64,
    y: f64,
    size: u32,
    anchor: &str,
    extra: &str,
    body: &str,
) {
    let _ = writeln!(
        out,
        r##"<text x="{x:.1}" y="{y:.1}" font-family="{FONT}" font-size="{size}" text-anchor="{anchor}"{extra}>{}</text>"##,
        escape(body)
    );
}

/// The `<svg>` element, a white page and the title.
pub(super) fn page(out: &mut String, width: f64, height: f64, title: &str) {
    let _ = writeln!(
        out,
        r##"<svg width="{width}" height="{height}" viewBox="0 0 {width} {height}" xmlns="http://www.w3.org/2000/svg">"##
    );
    let _ = writeln!(
        out,
        r##"<rect x="0" y="0" width="{width}" height="{height}" fill="#ffffff"/>"##
    );
    text(out, width / 2.0, 30.0, 20, "middle", "", title);
}

/// Width of the colour legend's bar (px).
const LEGEND_W: f64 = 18.0;

/// How J maps to a site's colour: viridis over the sites' J, the best yellow.
#[derive(Debug, Clone, Copy)]
pub(super) struct SiteColours {
    /// J's colour scale over the sites; `None` when no site has a J.
    scale: Option<Scale>,
    /// Whether the criterion is maximised (the best J is the largest).
    maximises: bool,
}

impl SiteColours {
    /// The scale over the sites' J (see [`site_costs`]).
    pub(super) fn new(sites: &[(usize, Option<f64>)], maximises: bool) -> Self {
        Self {
            scale: Scale::linear(sites.iter().filter_map(|s| s.1)),
            maximises,
        }
    }

    /// 0 for the best J in the criterion's sense, 1 for the worst: the best is
    /// yellow (as a strong input is in the modal-input map) and on top of the legend.
    fn toward_worst(&self, t: f64) -> f64 {
        if self.maximises {
            1.0 - t
        } else {
            t
        }
    }

    pub(super) fn best_word(&self) -> &'static str {
        if self.maximises {
            "largest"
        } else {
            "least"
        }
    }

    /// The fill of a site of J `j`; grey without one.
    pub(super) fn colour(&self, j: Option<f64>) -> String {
        match (j, self.scale) {
            (Some(j), Some(sc)) => hex(viridis(1.0 - self.toward_worst(sc.t(j)))),
            _ => GREY.to_string(),
        }
    }

    /// The legend with its top-left corner at (lx, ly), the bar lh high:
    /// the colour bar, then the grey swatch under it.
    pub(super) fn legend(&self, out: &mut String, lx: f64, ly: f64, lh: f64) {
        self.colour_bar(out, lx, ly, lh);
        self.grey_key(out, lx, ly, lh);
    }

    /// The colour bar: J's colours, the best on top,
    /// with value ticks (the bar itself only when some site has a J).
    fn colour_bar(&self, out: &mut String, lx: f64, ly: f64, lh: f64) {
        let lw = LEGEND_W;
        text(
            out,
            lx + lw / 2.0,
            ly - 28.0,
            14,
            "middle",
            "",
            "J per site",
        );
        text(
            out,
            lx + lw / 2.0,
            ly - 12.0,
            12,
            "middle",
            "",
            &format!("(yellow = {})", self.best_word()),
        );
        let Some(sc) = self.scale else {
            return;
        };
        const STEPS: usize = 50;
        for k in 0..STEPS {
            // Top of the bar is the best J (yellow), as on the beam.
            let t = (k as f64 + 0.5) / STEPS as f64;
            let y = ly + lh * k as f64 / STEPS as f64;
            let _ = writeln!(
                out,
                r##"<rect x="{lx:.1}" y="{y:.2}" width="{lw:.1}" height="{:.2}" fill="{}" stroke="none"/>"##,
                lh / STEPS as f64 + 0.3,
                hex(viridis(1.0 - t))
            );
        }
        let _ = writeln!(
            out,
            r##"<rect x="{lx:.1}" y="{ly:.1}" width="{lw:.1}" height="{lh:.1}" fill="none" stroke="#444" stroke-width="0.8"/>"##
        );
        let ticks: Vec<(f64, String)> = if sc.hi > sc.lo {
            let (t, _) = nice_ticks(sc.lo, sc.hi, 5);
            let mut t: Vec<(f64, String)> = t.into_iter().map(|v| (v, sig3(v))).collect();
            if t.len() < 2 {
                t = vec![(sc.lo, sig3(sc.lo)), (sc.hi, sig3(sc.hi))];
            }
            t
        } else {
            vec![(sc.lo, sig3(sc.lo))]
        };
        for (v, label) in ticks {
            let y = ly + lh * self.toward_worst(sc.t(v));
            let _ = writeln!(
                out,
                r##"<line x1="{:.1}" y1="{y:.1}" x2="{:.1}" y2="{y:.1}" stroke="#444" stroke-width="1"/>"##,
                lx + lw,
                lx + lw + 4.0
            );
            text(out, lx + lw + 7.0, y + 4.0, 12, "start", "", &label);
        }
    }

    /// The grey swatch under the legend: infeasible or not evaluated.
    fn grey_key(&self, out: &mut String, lx: f64, ly: f64, lh: f64) {
        let lw = LEGEND_W;
        let gy = ly + lh + 24.0;
        let _ = writeln!(
            out,
            r##"<rect x="{lx:.1}" y="{gy:.1}" width="{lw:.1}" height="12" fill="{GREY}" stroke="#444" stroke-width="0.8"/>"##
        );
        text(
            out,
            lx + lw + 7.0,
            gy + 10.0,
            12,
            "start",
            "",
            "infeasible /",
        );
        text(
            out,
            lx + lw + 7.0,
            gy + 24.0,
            12,
            "start",
            "",
            "not evaluated",
        );
    }
}
