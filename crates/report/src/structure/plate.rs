//! A plate's figures, seen from above (x to the right, y up):
//! `figures/structure.svg`, the element grid with every candidate patch site
//! coloured by J, the best placement outlined and numbered, the edges drawn
//! by their support; and `figures/modes.svg`, the lowest mode shapes as
//! colour maps of w (blue −, white 0, red +). Hand-written SVG.

use std::fmt::Write as _;

use quell_study::format::config_number;
use quell_study::model::PlateLayout;
use quell_study::results::placement_label;
use quell_study::StudyResults;

use super::model::Structure;
use super::modes::peak_normalised;
use super::scale::{hz, nice_ticks, tick_label};
use super::sites::{page, site_costs, text, SiteColours};
use crate::svg::Figure;
use crate::Result;

const WIDTH: f64 = 960.0;
const HEIGHT: f64 = 540.0;
/// The modes figure's height: two rows of panels and the colour key.
const MODES_HEIGHT: f64 = 600.0;

/// Where a plate of a × b metres is drawn: its lower-left corner (px) and
/// px per metre, fitting a box of `w` × `h` px whose top-left is (left, top).
#[derive(Debug, Clone, Copy)]
struct View {
    x0: f64,
    y0: f64,
    px: f64,
}

impl View {
    fn fit(layout: &PlateLayout, left: f64, top: f64, w: f64, h: f64) -> Self {
        let px = (w / layout.length_x).min(h / layout.length_y);
        Self {
            x0: left,
            y0: top + layout.length_y * px,
            px,
        }
    }

    fn x(&self, metres: f64) -> f64 {
        self.x0 + metres * self.px
    }

    fn y(&self, metres: f64) -> f64 {
        self.y0 - metres * self.px
    }

    /// x, y (top), width, height (px) of element (i, j).
    fn element(&self, l: &PlateLayout, i: usize, j: usize) -> (f64, f64, f64, f64) {
        let hx = l.length_x / l.elements[0] as f64;
        let hy = l.length_y / l.elements[1] as f64;
        (
            self.x(i as f64 * hx),
            self.y((j + 1) as f64 * hy),
            hx * self.px,
            hy * self.px,
        )
    }
}

/// Element (i, j) of location ℓ = j·nx + i + 1, or `None` outside the grid.
fn element_of(l: &PlateLayout, location: usize) -> Option<(usize, usize)> {
    let [nx, ny] = l.elements;
    (1..=nx * ny)
        .contains(&location)
        .then(|| ((location - 1) % nx, (location - 1) / nx))
}

/// An edge: its name, its support, its ends (m).
type EdgeLine<'a> = (&'static str, &'a str, (f64, f64), (f64, f64));

/// The four edges.
fn edges(l: &PlateLayout) -> [EdgeLine<'_>; 4] {
    let (a, b) = (l.length_x, l.length_y);
    [
        ("x0", l.edges[0].as_str(), (0.0, 0.0), (0.0, b)),
        ("x1", l.edges[1].as_str(), (a, 0.0), (a, b)),
        ("y0", l.edges[2].as_str(), (0.0, 0.0), (a, 0.0)),
        ("y1", l.edges[3].as_str(), (0.0, b), (a, b)),
    ]
}

/// The edges: clamped a thick line hatched outward, simply supported a
/// thick dashed line, free the plate's thin outline.
fn draw_edges(out: &mut String, l: &PlateLayout, v: &View) {
    let (cx, cy) = (l.length_x / 2.0, l.length_y / 2.0);
    for (_, kind, (xa, ya), (xb, yb)) in edges(l) {
        let (x1, y1, x2, y2) = (v.x(xa), v.y(ya), v.x(xb), v.y(yb));
        match kind {
            "clamped" => {
                // Outward unit normal (px): away from the plate's centre.
                let (nx, ny): (f64, f64) = if xa == xb {
                    (if xa < cx { -1.0 } else { 1.0 }, 0.0)
                } else {
                    (0.0, if ya < cy { 1.0 } else { -1.0 })
                };
                let len = ((x2 - x1).powi(2) + (y2 - y1).powi(2)).sqrt();
                let steps = (len / 9.0).floor() as usize;
                for k in 0..=steps {
                    let t = k as f64 / steps.max(1) as f64;
                    let (px, py) = (x1 + t * (x2 - x1), y1 + t * (y2 - y1));
                    let _ = writeln!(
                        out,
                        r##"<line x1="{px:.1}" y1="{py:.1}" x2="{:.1}" y2="{:.1}" stroke="#555" stroke-width="1"/>"##,
                        px + 12.0 * nx + 6.0 * ny.abs(),
                        py + 12.0 * ny + 6.0 * nx.abs()
                    );
                }
                let _ = writeln!(
                    out,
                    r##"<line class="edge-clamped" x1="{x1:.1}" y1="{y1:.1}" x2="{x2:.1}" y2="{y2:.1}" stroke="#222" stroke-width="4"/>"##
                );
            }
            "simply_supported" => {
                let _ = writeln!(
                    out,
                    r##"<line class="edge-simply-supported" x1="{x1:.1}" y1="{y1:.1}" x2="{x2:.1}" y2="{y2:.1}" stroke="#222" stroke-width="3.5" stroke-dasharray="9 5"/>"##
                );
            }
            _ => {}
        }
    }
}

/// x and y axes (m) along the plate's lower and left edges.
fn axes(out: &mut String, l: &PlateLayout, v: &View) {
    let (xt, xs) = nice_ticks(0.0, l.length_x, 6);
    for t in xt {
        let x = v.x(t);
        let y = v.y0 + 18.0;
        let _ = writeln!(
            out,
            r##"<line x1="{x:.1}" y1="{:.1}" x2="{x:.1}" y2="{:.1}" stroke="#444" stroke-width="1"/>"##,
            y - 4.0,
            y + 2.0
        );
        text(out, x, y + 16.0, 12, "middle", "", &tick_label(t, xs));
    }
    text(
        out,
        v.x(l.length_x / 2.0),
        v.y0 + 56.0,
        14,
        "middle",
        "",
        "x (m)",
    );
    let (yt, ys) = nice_ticks(0.0, l.length_y, 5);
    for t in yt {
        let y = v.y(t);
        let x = v.x0 - 18.0;
        let _ = writeln!(
            out,
            r##"<line x1="{:.1}" y1="{y:.1}" x2="{:.1}" y2="{y:.1}" stroke="#444" stroke-width="1"/>"##,
            x - 2.0,
            x + 4.0
        );
        text(out, x - 5.0, y + 4.0, 12, "end", "", &tick_label(t, ys));
    }
    text(
        out,
        v.x0 - 62.0,
        v.y(l.length_y / 2.0),
        14,
        "middle",
        &format!(
            r#" transform="rotate(-90 {:.1} {:.1})""#,
            v.x0 - 62.0,
            v.y(l.length_y / 2.0)
        ),
        "y (m)",
    );
}

/// `figures/structure.svg` for plates; `None` otherwise.
pub fn structure_figure(s: &Structure, results: &StudyResults) -> Result<Option<Figure>> {
    let Some(l) = &s.plate else {
        return Ok(None);
    };
    let sites = site_costs(results, &s.candidates);
    let colours = SiteColours::new(&sites, results.maximises());
    let v = View::fit(l, 110.0, 70.0, 640.0, 370.0);
    let title = "The plate from above and J per patch site".to_string();
    let mut out = String::new();
    page(&mut out, WIDTH, HEIGHT, &title);
    let [nx, ny] = l.elements;
    // Every element, light grey; the candidate sites over them in J's colour.
    for j in 0..ny {
        for i in 0..nx {
            let (x, y, w, h) = v.element(l, i, j);
            let _ = writeln!(
                out,
                r##"<rect x="{x:.2}" y="{y:.2}" width="{w:.2}" height="{h:.2}" fill="#f4f4f4" stroke="#ccc" stroke-width="0.4"/>"##
            );
        }
    }
    for &(loc, cost) in &sites {
        let Some((i, j)) = element_of(l, loc) else {
            continue;
        };
        let (x, y, w, h) = v.element(l, i, j);
        let _ = writeln!(
            out,
            r##"<rect class="site" data-location="{loc}" x="{x:.2}" y="{y:.2}" width="{w:.2}" height="{h:.2}" fill="{}" stroke="#555" stroke-width="0.4"><title>site {loc}, element ({i}, {j}): J = {}</title></rect>"##,
            colours.colour(cost),
            cost.map_or(
                "infeasible or not evaluated".to_string(),
                quell_study::results::sig3
            )
        );
    }
    let _ = writeln!(
        out,
        r##"<rect x="{:.1}" y="{:.1}" width="{:.1}" height="{:.1}" fill="none" stroke="#444" stroke-width="1"/>"##,
        v.x0,
        v.y(l.length_y),
        l.length_x * v.px,
        l.length_y * v.px
    );
    draw_edges(&mut out, l, &v);
    let best: Vec<usize> = results
        .best
        .as_ref()
        .map(|b| b.locations.clone())
        .unwrap_or_default();
    for &loc in &best {
        let Some((i, j)) = element_of(l, loc) else {
            continue;
        };
        let (x, y, w, h) = v.element(l, i, j);
        let _ = writeln!(
            out,
            r##"<rect class="best" x="{:.2}" y="{:.2}" width="{:.2}" height="{:.2}" fill="none" stroke="#d7301f" stroke-width="3"/>"##,
            x - 1.0,
            y - 1.0,
            w + 2.0,
            h + 2.0
        );
        text(
            &mut out,
            x + w / 2.0,
            y + h / 2.0 + 4.5,
            12,
            "middle",
            r##" font-weight="bold" fill="#d7301f" class="best-label""##,
            &loc.to_string(),
        );
    }
    axes(&mut out, l, &v);
    colours.legend(&mut out, 830.0, 110.0, 220.0);
    // The edge key under the drawing.
    let key_y = HEIGHT - 22.0;
    let _ = writeln!(
        out,
        r##"<line x1="110" y1="{key_y:.1}" x2="140" y2="{key_y:.1}" stroke="#222" stroke-width="4"/>"##
    );
    text(&mut out, 146.0, key_y + 4.0, 12, "start", "", "clamped");
    let _ = writeln!(
        out,
        r##"<line x1="220" y1="{key_y:.1}" x2="250" y2="{key_y:.1}" stroke="#222" stroke-width="3.5" stroke-dasharray="9 5"/>"##
    );
    text(
        &mut out,
        256.0,
        key_y + 4.0,
        12,
        "start",
        "",
        "simply supported",
    );
    let _ = writeln!(
        out,
        r##"<line x1="380" y1="{key_y:.1}" x2="410" y2="{key_y:.1}" stroke="#444" stroke-width="1"/>"##
    );
    text(&mut out, 416.0, key_y + 4.0, 12, "start", "", "free");
    text(
        &mut out,
        470.0,
        key_y + 4.0,
        12,
        "start",
        r##" fill="#d7301f""##,
        "▭ the best placement (site numbers)",
    );
    out.push_str("</svg>\n");
    let count = results.config.actuators.count;
    let edge_words: Vec<String> = edges(l)
        .iter()
        .map(|(name, kind, _, _)| format!("{name} {}", kind.replace('_', " ")))
        .collect();
    let caption = format!(
        "The plate from above, {} × {} m, {nx} × {ny} elements (edges: {}), its {} candidate patch sites coloured by {} (yellow = the best, {} J; grey: infeasible or not evaluated); the best placement ({}) outlined in red, with its site numbers (site j·{nx} + i + 1 is element (i, j), counted from x = 0, y = 0).",
        config_number(l.length_x),
        config_number(l.length_y),
        edge_words.join(", "),
        sites.len(),
        if count == 1 {
            "the J of the placement with its one patch there".to_string()
        } else {
            format!("the best J among the evaluated placements of {count} patches that include the site")
        },
        colours.best_word(),
        if best.is_empty() {
            "none".to_string()
        } else {
            placement_label(&best)
        }
    );
    Ok(Some(Figure {
        file: "figures/structure.svg".to_string(),
        title,
        caption,
        svg: out,
    }))
}

/// Blue (−1), white (0), red (+1).
fn diverging(t: f64) -> String {
    let t = t.clamp(-1.0, 1.0);
    let (end, s) = if t < 0.0 {
        ((33.0, 102.0, 172.0), -t)
    } else {
        ((178.0, 24.0, 43.0), t)
    };
    let mix = |c: f64| (255.0 + (c - 255.0) * s).round() as u8;
    format!("#{:02x}{:02x}{:02x}", mix(end.0), mix(end.1), mix(end.2))
}

/// `figures/modes.svg` for plates: each of the lowest modes as a colour map
/// of w over the plate (each element the mean of its corners), peak +1.
pub fn modes_figure(s: &Structure) -> Result<Option<Figure>> {
    let Some(l) = &s.plate else {
        return Ok(None);
    };
    let shown = s.mode_shapes.ncols();
    if shown == 0 || s.mode_shapes.nrows() != l.displacement_nodes.len() {
        return Ok(None);
    }
    let shapes = peak_normalised(&s.mode_shapes);
    let [nx, ny] = l.elements;
    let nodes = (nx + 1) * (ny + 1);
    let title = format!("Mode shape{} 1–{shown}", if shown == 1 { "" } else { "s" });
    let mut out = String::new();
    page(&mut out, WIDTH, MODES_HEIGHT, &title);
    let (cols, panel_w, panel_h) = (2, 400.0, 230.0);
    for mode in 0..shown {
        let mut w = vec![0.0; nodes];
        for (row, &node) in l.displacement_nodes.iter().enumerate() {
            if node < nodes {
                w[node] = shapes[(row, mode)];
            }
        }
        let (c, r) = (mode % cols, mode / cols);
        let left = 70.0 + c as f64 * (panel_w + 60.0);
        let top = 80.0 + r as f64 * (panel_h + 25.0);
        let v = View::fit(l, left, top, panel_w, panel_h - 20.0);
        for j in 0..ny {
            for i in 0..nx {
                let corner = |di: usize, dj: usize| w[(j + dj) * (nx + 1) + i + di];
                let mean = (corner(0, 0) + corner(1, 0) + corner(1, 1) + corner(0, 1)) / 4.0;
                let (x, y, ew, eh) = v.element(l, i, j);
                let _ = writeln!(
                    out,
                    r##"<rect class="cell" data-mode="{}" data-element="{i},{j}" data-w="{mean:.6}" x="{x:.2}" y="{y:.2}" width="{:.2}" height="{:.2}" fill="{}" stroke="none"/>"##,
                    mode + 1,
                    ew + 0.3,
                    eh + 0.3,
                    diverging(mean)
                );
            }
        }
        let _ = writeln!(
            out,
            r##"<rect x="{:.1}" y="{:.1}" width="{:.1}" height="{:.1}" fill="none" stroke="#444" stroke-width="1"/>"##,
            v.x0,
            v.y(l.length_y),
            l.length_x * v.px,
            l.length_y * v.px
        );
        draw_edges(&mut out, l, &v);
        text(
            &mut out,
            v.x0,
            v.y(l.length_y) - 8.0,
            14,
            "start",
            "",
            &format!(
                "mode {}: {}",
                mode + 1,
                s.frequencies_hz
                    .get(mode)
                    .map_or("?".to_string(), |f| hz(*f))
            ),
        );
    }
    // The colour key.
    let ky = MODES_HEIGHT - 30.0;
    for k in 0..=40 {
        let t = -1.0 + 2.0 * k as f64 / 40.0;
        let _ = writeln!(
            out,
            r##"<rect x="{:.1}" y="{ky:.1}" width="6.5" height="12" fill="{}" stroke="none"/>"##,
            330.0 + 6.0 * k as f64,
            diverging(t)
        );
    }
    text(&mut out, 322.0, ky + 10.0, 12, "end", "", "w / peak  −1");
    text(&mut out, 580.0, ky + 10.0, 12, "start", "", "+1");
    out.push_str("</svg>\n");
    let caption = format!(
        "The {shown} lowest mode shape{} of the plate seen from above (x to the right, y up), w as colour: each scaled so that its largest displacement is +1 (red), −1 blue, white the nodal lines; each element shows the mean of its four corners.",
        if shown == 1 { "" } else { "s" }
    );
    Ok(Some(Figure {
        file: "figures/modes.svg".to_string(),
        title,
        caption,
        svg: out,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn diverging_ends_and_middle() {
        assert_eq!(diverging(0.0), "#ffffff");
        assert_eq!(diverging(1.0), "#b2182b");
        assert_eq!(diverging(-1.0), "#2166ac");
    }

    #[test]
    fn locations_map_to_elements_row_by_row() {
        let l = PlateLayout {
            length_x: 0.4,
            length_y: 0.3,
            elements: [16, 12],
            edges: ["clamped", "free", "free", "free"].map(String::from),
            displacement_nodes: vec![],
        };
        assert_eq!(element_of(&l, 1), Some((0, 0)));
        assert_eq!(element_of(&l, 17), Some((0, 1)));
        assert_eq!(element_of(&l, 192), Some((15, 11)));
        assert_eq!(element_of(&l, 193), None);
    }
}
