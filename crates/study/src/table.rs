//! The paper's Table 1 for any study: one model of the table, rendered as
//! Markdown (table.md), aligned text (the terminal) and HTML (report.html).
//!
//! Columns: placement, J (three significant digits, as the paper prints
//! 2.24, 4.90, 1.71), J / J_best (J_best / J for a maximised criterion,
//! two decimals), the gain K (four decimals, as eqs. 9, 11, 13), or the
//! reason a placement failed.

use std::fmt::Write as _;

use crate::format::{gain_label, placement_label, sig3};
use crate::results::StudyResults;

/// One row of the table.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TableRow {
    /// "3" or "2+5".
    pub placement: String,
    /// Whether this is the best placement.
    pub best: bool,
    /// J, or `–` when infeasible.
    pub cost: String,
    /// The ratio to the best, or `–`.
    pub ratio: String,
    /// The gain, or `failed: <reason>`.
    pub gain: String,
}

/// The table: headings, rows, and how many placements it leaves out.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Table {
    /// `J / J_best` or `J_best / J`.
    pub ratio_heading: &'static str,
    /// The rows shown.
    pub rows: Vec<TableRow>,
    /// Placements kept in results.json.
    pub kept: usize,
    /// Placements evaluated (more than `kept` when results.json keeps only the best).
    pub evaluated: usize,
}

/// The gain column's heading.
const GAIN: &str = "gain K (u = −Kx)";

impl StudyResults {
    /// The table (table.md, the terminal, report.html) of
    /// [`StudyResults::table_rows`]`(limit)`.
    pub fn table(&self, limit: usize) -> Table {
        Table::of(self, limit)
    }
}

impl Table {
    /// The rows of [`StudyResults::table_rows`]`(limit)`.
    pub fn of(results: &StudyResults, limit: usize) -> Self {
        let best = results.best.as_ref();
        let rows = results
            .table_rows(limit)
            .into_iter()
            .map(|r| {
                let is_best = best.is_some_and(|b| b.locations == r.locations);
                let placement = placement_label(&r.locations);
                match (r.cost, &r.gain) {
                    (Some(j), Some(k)) => TableRow {
                        placement,
                        best: is_best,
                        cost: sig3(j),
                        ratio: best.map_or("–".to_string(), |b| results.ratio(j, b.cost)),
                        gain: gain_label(k),
                    },
                    _ => TableRow {
                        placement,
                        best: false,
                        cost: "–".into(),
                        ratio: "–".into(),
                        gain: format!("failed: {}", r.error.as_deref().unwrap_or("infeasible")),
                    },
                }
            })
            .collect();
        Self {
            ratio_heading: if results.maximises() {
                "J_best / J"
            } else {
                "J / J_best"
            },
            rows,
            kept: results.evaluated.len(),
            evaluated: results
                .search
                .unique_evaluations
                .max(results.evaluated.len()),
        }
    }

    /// What the table leaves out, as a sentence; `None` when it shows every placement.
    pub fn note(&self) -> Option<String> {
        if self.rows.len() == self.evaluated {
            return None;
        }
        let mut note = format!(
            "{} of {} placements shown, best first",
            self.rows.len(),
            self.evaluated
        );
        if self.kept < self.evaluated {
            let _ = write!(note, "; results.json keeps the best {}", self.kept);
        }
        note.push('.');
        Some(note)
    }

    fn label(row: &TableRow) -> String {
        if row.best {
            format!("{} (best)", row.placement)
        } else {
            row.placement.clone()
        }
    }

    /// Markdown (table.md).
    pub fn to_markdown(&self) -> String {
        let mut out = String::new();
        let _ = writeln!(out, "| placement | J | {} | {GAIN} |", self.ratio_heading);
        let _ = writeln!(out, "|---|---|---|---|");
        for r in &self.rows {
            let _ = writeln!(
                out,
                "| {} | {} | {} | {} |",
                Self::label(r),
                r.cost,
                r.ratio,
                r.gain.replace('|', "\\|")
            );
        }
        if let Some(note) = self.note() {
            let _ = writeln!(out, "\n{note}");
        }
        out
    }

    /// Aligned plain text, for a terminal (ASCII headings).
    pub fn to_text(&self) -> String {
        let head = [
            "placement".to_string(),
            "J".to_string(),
            self.ratio_heading.replace(' ', ""),
            "gain K (u = -Kx)".to_string(),
        ];
        let body: Vec<[String; 4]> = self
            .rows
            .iter()
            .map(|r| {
                [
                    r.placement.clone(),
                    r.cost.clone(),
                    r.ratio.clone(),
                    r.gain.clone(),
                ]
            })
            .collect();
        let width: Vec<usize> = (0..4)
            .map(|c| {
                body.iter()
                    .chain(std::iter::once(&head))
                    .map(|r| r[c].chars().count())
                    .max()
                    .unwrap_or(0)
            })
            .collect();
        let mut out = String::new();
        for row in std::iter::once(&head).chain(body.iter()) {
            let line: Vec<String> = row
                .iter()
                .zip(&width)
                .map(|(cell, w)| format!("{cell}{}", " ".repeat(w - cell.chars().count())))
                .collect();
            let _ = writeln!(out, "{}", line.join("  ").trim_end());
        }
        if let Some(note) = self.note() {
            let _ = writeln!(out, "({})", note.trim_end_matches('.'));
        }
        out
    }

    /// HTML (report.html): a `<table class="results">`, the best row marked
    /// `class="best"`, then the note.
    pub fn to_html(&self) -> String {
        let mut out = format!(
            "<table class=\"results\">\n<tr><th>placement</th><th>J</th><th>{}</th><th>{GAIN}</th></tr>\n",
            self.ratio_heading
        );
        for r in &self.rows {
            let class = if r.best { " class=\"best\"" } else { "" };
            let _ = writeln!(
                out,
                "<tr{class}><td>{}</td><td class=\"num\">{}</td><td class=\"num\">{}</td><td>{}</td></tr>",
                escape_html(&Self::label(r)),
                r.cost,
                r.ratio,
                escape_html(&r.gain)
            );
        }
        out.push_str("</table>\n");
        if let Some(note) = self.note() {
            let _ = writeln!(out, "<p>{}</p>", escape_html(&note));
        }
        out
    }
}

/// Escapes text for HTML element content and attribute values.
pub fn escape_html(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(rows: usize, kept: usize, evaluated: usize) -> Table {
        Table {
            ratio_heading: "J / J_best",
            rows: (0..rows)
                .map(|i| TableRow {
                    placement: format!("{}", i + 1),
                    best: i == 0,
                    cost: "1.71".into(),
                    ratio: "1.00".into(),
                    gain: "[1.0000]".into(),
                })
                .collect(),
            kept,
            evaluated,
        }
    }

    #[test]
    fn one_model_three_renderings() {
        let t = table(2, 2, 2);
        assert_eq!(t.note(), None);
        let md = t.to_markdown();
        assert!(md.contains("| 1 (best) | 1.71 | 1.00 | [1.0000] |"));
        let text = t.to_text();
        assert!(text.starts_with("placement  J     J/J_best  gain K (u = -Kx)\n"));
        let html = t.to_html();
        assert!(html.contains("<tr class=\"best\"><td>1 (best)</td>"));
    }

    #[test]
    fn notes_what_is_left_out() {
        assert_eq!(
            table(2, 5, 5).note().as_deref(),
            Some("2 of 5 placements shown, best first.")
        );
        assert_eq!(
            table(2, 1000, 1_124_250).note().as_deref(),
            Some("2 of 1124250 placements shown, best first; results.json keeps the best 1000.")
        );
    }

    #[test]
    fn escapes_markup() {
        assert_eq!(
            escape_html("a<b & \"c\">"),
            "a&lt;b &amp; &quot;c&quot;&gt;"
        );
    }
}
