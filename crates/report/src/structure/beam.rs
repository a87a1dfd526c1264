//! `figures/structure.svg`: the beam from x = 0 to L with its supports, J
//! per candidate patch site on it and as a strip of bars below, and a
//! colour legend. Hand-written SVG, one function per part of the drawing.

use std::fmt::Write as _;

use quell_study::format::config_number;
use quell_study::model::BeamLayout;
use quell_study::results::{placement_label, sig3};
use quell_study::StudyResults;

use super::model::Structure;
use super::scale::{nice_ticks, tick_label};
use super::sites::{page, site_costs, text, SiteColours, GREY};
use crate::svg::Figure;
use crate::Result;

/// Geometry of the beam drawing (px).
struct Frame {
    /// x of the beam's ends (x = 0 and x = L).
    left: f64,
    right: f64,
    length: f64,
}

impl Frame {
    fn x(&self, metres: f64) -> f64 {
        self.left + (self.right - self.left) * metres / self.length
    }
}

/// Top of the beam, its thickness, the patches' height (px).
const BEAM_TOP: f64 = 110.0;
const BEAM_H: f64 = 14.0;
const PATCH_H: f64 = 12.0;
/// The J strip: its baseline and the height of its tallest bar (px).
const STRIP_BASE: f64 = 392.0;
const STRIP_H: f64 = 130.0;
/// The colour legend's left and top edge, its width and height (px).
const LEGEND_X: f64 = 840.0;
const LEGEND_Y: f64 = 110.0;
const LEGEND_H: f64 = 200.0;

/// A support drawn at one end; `outward` is −1 at x = 0, +1 at x = L.
fn support(out: &mut String, kind: &str, x: f64, outward: f64) {
    let (top, bottom) = (BEAM_TOP - 34.0, BEAM_TOP + BEAM_H + 34.0);
    match kind {
        "clamped" => {
            let w = 22.0;
            let x0 = if outward < 0.0 { x - w } else { x };
            let _ = writeln!(
                out,
                r##"<rect class="support" x="{x0:.1}" y="{top:.1}" width="{w:.1}" height="{:.1}" fill="#e8e8e8" stroke="none"/>"##,
                bottom - top
            );
            let mut y = top;
            while y < bottom - 1.0 {
                let (xa, xb) = (x, x + outward * w);
                let _ = writeln!(
                    out,
                    r##"<line x1="{xa:.1}" y1="{:.1}" x2="{xb:.1}" y2="{:.1}" stroke="#555" stroke-width="1"/>"##,
                    y + 10.0,
                    y
                );
                y += 8.0;
            }
            let _ = writeln!(
                out,
                r##"<line x1="{x:.1}" y1="{top:.1}" x2="{x:.1}" y2="{bottom:.1}" stroke="#222" stroke-width="2.5"/>"##
            );
        }
        "pinned" => {
            let (apex, base, half) = (BEAM_TOP + BEAM_H, BEAM_TOP + BEAM_H + 22.0, 12.0);
            let _ = writeln!(
                out,
                r##"<polygon class="support" points="{x:.1},{apex:.1} {:.1},{base:.1} {:.1},{base:.1}" fill="#e8e8e8" stroke="#222" stroke-width="1.5"/>"##,
                x - half,
                x + half
            );
            let _ = writeln!(
                out,
                r##"<line x1="{:.1}" y1="{base:.1}" x2="{:.1}" y2="{base:.1}" stroke="#222" stroke-width="2"/>"##,
                x - 18.0,
                x + 18.0
            );
            let mut xi = x - 16.0;
            while xi <= x + 16.0 {
                let _ = writeln!(
                    out,
                    r##"<line x1="{xi:.1}" y1="{base:.1}" x2="{:.1}" y2="{:.1}" stroke="#555" stroke-width="1"/>"##,
                    xi - 6.0,
                    base + 7.0
                );
                xi += 8.0;
            }
        }
        _ => {}
    }
}

/// Width and height of the drawing (px).
const WIDTH: f64 = 960.0;
const HEIGHT: f64 = 460.0;

/// `figures/structure.svg` for beams; `None` otherwise.
pub fn structure_figure(s: &Structure, results: &StudyResults) -> Result<Option<Figure>> {
    let Some(beam) = &s.beam else {
        return Ok(None);
    };
    let elements = beam.node_positions.len().saturating_sub(1);
    if elements == 0 || beam.length.is_nan() || beam.length <= 0.0 {
        return Ok(None);
    }
    let sites: Vec<(usize, Option<f64>)> = site_costs(results, &s.candidates)
        .into_iter()
        .filter(|(e, _)| (1..=elements).contains(e))
        .collect();
    let d = Drawing {
        beam,
        frame: Frame {
            left: 90.0,
            right: 770.0,
            length: beam.length,
        },
        elements,
        colours: SiteColours::new(&sites, results.maximises()),
        sites,
    };
    let count = results.config.actuators.count;
    let best: Vec<usize> = results
        .best
        .as_ref()
        .map(|b| b.locations.clone())
        .unwrap_or_default();
    let (left_support, right_support) = beam
        .supports
        .split_once('-')
        .unwrap_or((beam.supports.as_str(), ""));
    let title = format!("The beam ({}) and J per patch site", beam.supports);
    let caption = d.caption(count, &best, left_support, right_support);
    let mut out = String::new();
    page(&mut out, WIDTH, HEIGHT, &title);
    d.beam_and_supports(&mut out, left_support, right_support);
    // Patches on the top face, then the best ones' outlines and labels on top of them all.
    d.patches(&mut out);
    d.best(&mut out, &best);
    d.x_axis(&mut out);
    let axis = d.strip_axis(&mut out, count);
    d.strip_bars(&mut out, &axis);
    d.strip_labels(&mut out);
    d.colours.legend(&mut out, LEGEND_X, LEGEND_Y, LEGEND_H);
    out.push_str("</svg>\n");
    Ok(Some(Figure {
        file: "figures/structure.svg".to_string(),
        title,
        caption,
        svg: out,
    }))
}

/// What every part of the drawing reads: where the beam and its sites are,
/// and how J maps to a colour.
struct Drawing<'a> {
    beam: &'a BeamLayout,
    frame: Frame,
    /// Elements of the beam: the sites drawn are 1 … elements.
    elements: usize,
    /// The sites on the beam and J per site (see [`site_costs`]).
    sites: Vec<(usize, Option<f64>)>,
    /// J's colours.
    colours: SiteColours,
}

/// The J axis of the strip: its ticks and the J of a full-height bar.
struct StripAxis {
    ticks: Vec<f64>,
    top: f64,
}

impl StripAxis {
    /// y (px) of the top of a bar of J `j`.
    fn y(&self, j: f64) -> f64 {
        STRIP_BASE - STRIP_H * (j / self.top).clamp(0.0, 1.0)
    }
}

impl Drawing<'_> {
    /// x and width (px) of element `e`'s patch, inset from its neighbours'.
    fn span(&self, e: usize) -> (f64, f64) {
        let (a, b) = (self.beam.node_positions[e - 1], self.beam.node_positions[e]);
        let (xa, xb) = (self.frame.x(a), self.frame.x(b));
        let inset = ((xb - xa) * 0.08).min(1.5);
        (xa + inset, (xb - xa - 2.0 * inset).max(0.5))
    }

    fn caption(&self, count: usize, best: &[usize], left: &str, right: &str) -> String {
        let per_site = if count == 1 {
            "the J of the placement with its one patch there".to_string()
        } else {
            format!(
                "the best J among the evaluated placements of {count} patches that include the site"
            )
        };
        format!(
            "The beam from x = 0 to L = {} m ({left} at x = 0, {right} at x = L) with its {} candidate patch sites, each coloured by {per_site} (yellow = the best, {} J; grey: infeasible or not evaluated); the best placement ({}) outlined and labelled. Below: the same J as bars at the sites' positions.",
            config_number(self.beam.length),
            self.sites.len(),
            self.colours.best_word(),
            if best.is_empty() {
                "none".to_string()
            } else {
                placement_label(best)
            }
        )
    }

    /// The beam and the supports at its ends.
    fn beam_and_supports(&self, out: &mut String, left: &str, right: &str) {
        let _ = writeln!(
            out,
            r##"<rect class="beam" x="{:.1}" y="{BEAM_TOP:.1}" width="{:.1}" height="{BEAM_H:.1}" fill="#9aa4ad" stroke="#444" stroke-width="1"/>"##,
            self.frame.left,
            self.frame.right - self.frame.left
        );
        support(out, left, self.frame.left, -1.0);
        support(out, right, self.frame.right, 1.0);
    }

    /// Every site's patch on the top face, coloured by its J.
    fn patches(&self, out: &mut String) {
        for &(e, j) in &self.sites {
            let (x, w) = self.span(e);
            let _ = writeln!(
                out,
                r##"<rect class="site" data-element="{e}" x="{x:.2}" y="{:.1}" width="{w:.2}" height="{PATCH_H:.1}" fill="{}" stroke="#333" stroke-width="0.5"><title>element {e}: J = {}</title></rect>"##,
                BEAM_TOP - PATCH_H,
                self.colours.colour(j),
                j.map_or("infeasible or not evaluated".to_string(), sig3)
            );
        }
    }

    /// The best placement's patches: outlined and labelled.
    fn best(&self, out: &mut String, best: &[usize]) {
        let mut last_label: Option<f64> = None;
        let mut row = 0;
        for &e in best.iter().filter(|e| (1..=self.elements).contains(*e)) {
            let (x, w) = self.span(e);
            let _ = writeln!(
                out,
                r##"<rect class="best" x="{:.2}" y="{:.1}" width="{:.2}" height="{:.1}" fill="none" stroke="#000" stroke-width="2.5"/>"##,
                x - 1.5,
                BEAM_TOP - PATCH_H - 1.5,
                w + 3.0,
                PATCH_H + 3.0
            );
            let cx = x + w / 2.0;
            // Labels of neighbouring best patches go on alternate rows so they do not overlap.
            row = match last_label {
                Some(prev) if cx - prev < 90.0 => 1 - row,
                _ => 0,
            };
            last_label = Some(cx);
            let y = BEAM_TOP - PATCH_H - 10.0 - 18.0 * f64::from(row);
            // Near an end the label runs inward, clear of the support.
            let (lx, anchor) = if cx - self.frame.left < 70.0 {
                (x, "start")
            } else if self.frame.right - cx < 70.0 {
                (x + w, "end")
            } else {
                (cx, "middle")
            };
            text(
                out,
                lx,
                y,
                14,
                anchor,
                r#" font-weight="bold" class="best-label""#,
                &format!("best: element {e}"),
            );
        }
    }

    /// The x axis under the beam (m).
    fn x_axis(&self, out: &mut String) {
        let frame = &self.frame;
        let axis_y = BEAM_TOP + BEAM_H + 62.0;
        let _ = writeln!(
            out,
            r##"<line x1="{:.1}" y1="{axis_y:.1}" x2="{:.1}" y2="{axis_y:.1}" stroke="#222" stroke-width="1"/>"##,
            frame.left, frame.right
        );
        let (ticks, step) = nice_ticks(0.0, self.beam.length, 10);
        for v in ticks {
            let x = frame.x(v);
            let _ = writeln!(
                out,
                r##"<line x1="{x:.1}" y1="{axis_y:.1}" x2="{x:.1}" y2="{:.1}" stroke="#222" stroke-width="1"/>"##,
                axis_y + 5.0
            );
            text(
                out,
                x,
                axis_y + 19.0,
                13,
                "middle",
                "",
                &tick_label(v, step),
            );
        }
        text(
            out,
            frame.right + 30.0,
            axis_y + 4.0,
            14,
            "start",
            "",
            "x (m)",
        );
    }

    /// The strip's heading, its J grid lines and ticks, its J axis; returns
    /// the axis the bars are drawn on.
    fn strip_axis(&self, out: &mut String, count: usize) -> StripAxis {
        let frame = &self.frame;
        let strip_top = STRIP_BASE - STRIP_H;
        text(
            out,
            frame.left,
            strip_top - 16.0,
            15,
            "start",
            "",
            &format!(
                "J per site along the beam{}",
                if count == 1 {
                    String::new()
                } else {
                    " (best placement containing the site)".to_string()
                }
            ),
        );
        let top_j = self
            .sites
            .iter()
            .filter_map(|s| s.1)
            .filter(|j| j.is_finite())
            .fold(0.0_f64, f64::max);
        let (ticks, _) = nice_ticks(0.0, if top_j > 0.0 { top_j } else { 1.0 }, 4);
        let top = ticks
            .last()
            .copied()
            .filter(|t| *t >= top_j && *t > 0.0)
            .unwrap_or(if top_j > 0.0 { top_j } else { 1.0 });
        let axis = StripAxis { ticks, top };
        for &t in &axis.ticks {
            let y = axis.y(t);
            let _ = writeln!(
                out,
                r##"<line x1="{:.1}" y1="{y:.1}" x2="{:.1}" y2="{y:.1}" stroke="#ececec" stroke-width="1"/>"##,
                frame.left, frame.right
            );
            text(out, frame.left - 8.0, y + 4.0, 12, "end", "", &sig3(t));
        }
        let _ = writeln!(
            out,
            r##"<line x1="{:.1}" y1="{strip_top:.1}" x2="{:.1}" y2="{STRIP_BASE:.1}" stroke="#222" stroke-width="1"/>"##,
            frame.left, frame.left
        );
        text(
            out,
            22.0,
            STRIP_BASE - STRIP_H / 2.0,
            14,
            "middle",
            &format!(
                r#" transform="rotate(-90 22 {:.1})""#,
                STRIP_BASE - STRIP_H / 2.0
            ),
            "J",
        );
        axis
    }

    /// A bar of J per site at the site's position (a grey stub without J),
    /// and the strip's baseline.
    fn strip_bars(&self, out: &mut String, axis: &StripAxis) {
        for &(e, j) in &self.sites {
            let (x, w) = self.span(e);
            match j {
                Some(j) => {
                    let y = axis.y(j);
                    let _ = writeln!(
                        out,
                        r##"<rect class="bar" data-element="{e}" x="{x:.2}" y="{y:.2}" width="{w:.2}" height="{:.2}" fill="{}"><title>element {e}: J = {}</title></rect>"##,
                        STRIP_BASE - y,
                        self.colours.colour(Some(j)),
                        sig3(j)
                    );
                }
                None => {
                    let _ = writeln!(
                        out,
                        r##"<rect class="bar" data-element="{e}" x="{x:.2}" y="{:.2}" width="{w:.2}" height="4" fill="{GREY}"><title>element {e}: infeasible or not evaluated</title></rect>"##,
                        STRIP_BASE - 4.0
                    );
                }
            }
        }
        let _ = writeln!(
            out,
            r##"<line x1="{:.1}" y1="{STRIP_BASE:.1}" x2="{:.1}" y2="{STRIP_BASE:.1}" stroke="#222" stroke-width="1"/>"##,
            self.frame.left, self.frame.right
        );
    }

    /// Element numbers under the strip (every one when they fit, else every
    /// k-th) and the axis's name.
    fn strip_labels(&self, out: &mut String) {
        let frame = &self.frame;
        let per = (frame.right - frame.left) / self.elements as f64;
        let every = (28.0 / per).ceil().max(1.0) as usize;
        let labelled = |e: usize| e % every == 0 || (e == 1 && (every - 1) as f64 * per >= 24.0);
        for &(e, _) in self.sites.iter().filter(|(e, _)| labelled(*e)) {
            let (x, w) = self.span(e);
            text(
                out,
                x + w / 2.0,
                STRIP_BASE + 16.0,
                12,
                "middle",
                "",
                &e.to_string(),
            );
        }
        text(
            out,
            (frame.left + frame.right) / 2.0,
            STRIP_BASE + 36.0,
            14,
            "middle",
            "",
            "patch site (element)",
        );
    }
}
