//! The comparison: one row per implementation, the tables printed, and the
//! check that every row agrees with quell's.

/// Largest relative difference in J allowed between two implementations.
pub(super) const J_TOLERANCE: f64 = 1e-6;

/// One implementation's row of the table.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Row {
    /// `quell`, `python-control` or `scipy`.
    pub(super) name: String,
    /// Median time of one study, ns.
    pub(super) median_ns: f64,
    /// How the median was measured.
    pub(super) measured: String,
    /// J per location of `locations`.
    pub(super) j: Vec<f64>,
    /// The best location.
    pub(super) best: usize,
}

/// A duration in ns with a readable unit.
fn human(ns: f64) -> String {
    if ns >= 1e9 {
        format!("{:.2} s", ns / 1e9)
    } else if ns >= 1e6 {
        format!("{:.2} ms", ns / 1e6)
    } else if ns >= 1e3 {
        format!("{:.1} µs", ns / 1e3)
    } else {
        format!("{ns:.0} ns")
    }
}

/// A ratio to quell's time.
fn ratio(x: f64) -> String {
    if x >= 10.0 {
        format!("{x:.0}×")
    } else {
        format!("{x:.2}×")
    }
}

/// The tables: time and best location per implementation, then J per
/// location (one column per implementation); `rows[0]` is quell.
pub(super) fn render(title: &str, rows: &[Row], locations: &[usize]) -> String {
    let base = rows.first().map_or(f64::NAN, |r| r.median_ns);
    let mut s = format!("\n{title}, one thread\n");
    s.push_str(&format!(
        "{:<16} {:>12} {:>9}  best\n",
        "implementation", "median/study", "vs quell"
    ));
    for r in rows {
        s.push_str(&format!(
            "{:<16} {:>12} {:>9}  {:>4}\n",
            r.name,
            human(r.median_ns),
            ratio(r.median_ns / base),
            r.best
        ));
    }
    s.push('\n');
    s.push_str(&format!("{:<8}", "J"));
    for r in rows {
        s.push_str(&format!("  {:>16}", r.name));
    }
    s.push('\n');
    for (i, l) in locations.iter().enumerate() {
        s.push_str(&format!("{:<8}", format!("J({l})")));
        for r in rows {
            match r.j.get(i) {
                Some(j) => s.push_str(&format!("  {j:>16.10}")),
                None => s.push_str(&format!("  {:>16}", "—")),
            }
        }
        s.push('\n');
    }
    s.push('\n');
    for r in rows {
        s.push_str(&format!("{}: {}\n", r.name, r.measured));
    }
    s.push_str(WORK_COMPARED);
    s
}

/// What each row's time covers: not the same split of the work.
const WORK_COMPARED: &str = "work timed: quell's study is built once, untimed \
(Study::from_json: the model and its one all-locations ZOH), and each timed run \
designs every placement from the columns of that ZOH; the Python rows do a c2d \
(ZOH) per placement inside the timed run.\n";

/// |a − b| / max(|a|, |b|), 0 when both are 0.
pub(super) fn relative(a: f64, b: f64) -> f64 {
    let scale = a.abs().max(b.abs());
    if scale == 0.0 {
        0.0
    } else {
        (a - b).abs() / scale
    }
}

/// The largest relative difference in J of any row to `rows[0]`.
pub(super) fn largest_difference(rows: &[Row]) -> f64 {
    let Some((base, rest)) = rows.split_first() else {
        return 0.0;
    };
    rest.iter()
        .flat_map(|r| r.j.iter().zip(&base.j).map(|(&a, &b)| relative(a, b)))
        .fold(0.0, f64::max)
}

/// Every disagreement of a row with `rows[0]` (quell): J beyond the tolerance
/// (or not finite), or another best location.
pub(super) fn disagreements(rows: &[Row], locations: &[usize]) -> Vec<String> {
    let Some((base, rest)) = rows.split_first() else {
        return vec!["no implementations".into()];
    };
    let mut out = Vec::new();
    for r in rest {
        if r.j.len() != base.j.len() {
            out.push(format!(
                "{}: {} values of J, {} has {}",
                r.name,
                r.j.len(),
                base.name,
                base.j.len()
            ));
            continue;
        }
        for (i, (&a, &b)) in r.j.iter().zip(&base.j).enumerate() {
            let d = relative(a, b);
            if d.is_nan() || d > J_TOLERANCE {
                out.push(format!(
                    "{}: J({}) = {a:.12} but {} has {b:.12} (relative difference {d:.2e})",
                    r.name,
                    locations.get(i).map_or(i + 1, |&l| l),
                    base.name
                ));
            }
        }
        if r.best != base.best {
            out.push(format!(
                "{}: best location {} but {} has {}",
                r.name, r.best, base.name, base.best
            ));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(name: &str, j: Vec<f64>, best: usize) -> Row {
        Row {
            name: name.into(),
            median_ns: 1e5,
            measured: String::new(),
            j,
            best,
        }
    }

    #[test]
    fn agreement_and_disagreement() {
        let quell = row("quell", vec![2.2391521236, 4.896266299, 1.707476002], 3);
        let close = row(
            "scipy",
            vec![2.2391521236 * (1.0 + 1e-9), 4.896266299, 1.707476002],
            3,
        );
        assert!(disagreements(&[quell.clone(), close.clone()], &[1, 2, 3]).is_empty());
        assert!(largest_difference(&[quell.clone(), close]) < 2e-9);

        let far = row(
            "python-control",
            vec![2.2391521236 * (1.0 + 1e-5), 4.896266299, f64::NAN],
            2,
        );
        let problems = disagreements(&[quell, far], &[1, 2, 3]);
        assert_eq!(problems.len(), 3, "{problems:?}");
        assert!(problems[0].contains("J(1)"));
        assert!(problems[1].contains("J(3)"));
        assert!(problems[2].contains("best location 2"));
    }

    #[test]
    fn table_has_ratios_and_units() {
        let mut quell = row("quell", vec![2.2, 4.9, 1.7], 3);
        quell.median_ns = 100_000.0;
        let mut pc = row("python-control", vec![2.2, 4.9, 1.7], 3);
        pc.median_ns = 47_000_000.0;
        let t = render("the paper's study", &[quell, pc], &[1, 2, 3]);
        assert!(t.contains("100.0 µs"), "{t}");
        assert!(t.contains("47.00 ms"), "{t}");
        assert!(t.contains("470×"), "{t}");
        assert!(t.contains("1.00×"), "{t}");
        assert!(t.contains("J(3)"), "{t}");
        assert!(t.starts_with("\nthe paper's study, one thread\n"), "{t}");
        // J(2) of both implementations on one line.
        let line = t.lines().find(|l| l.starts_with("J(2)")).unwrap();
        assert_eq!(line.matches("4.9000000000").count(), 2, "{t}");
    }
}
