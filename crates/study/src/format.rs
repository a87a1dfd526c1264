//! How a study prints its numbers and placements: J to three significant
//! digits (as the paper does), gains to four decimals, placements as `2+5`,
//! and the config's own numbers (a Young's modulus, a d₃₁, a time step) as
//! an engineer writes them, [`config_number`].

/// "3" or "2+5".
pub fn placement_label(locations: &[usize]) -> String {
    locations
        .iter()
        .map(usize::to_string)
        .collect::<Vec<_>>()
        .join("+")
}

/// Most gain entries a table cell prints in full; a bigger K (a physical
/// model of hundreds of DOFs has 2n per actuator) is abridged to the first
/// [`GAIN_HEAD`] and last [`GAIN_TAIL`] entries of each row and its shape.
pub const MAX_GAIN_ENTRIES: usize = 16;

/// Entries kept at the start of an abridged gain row.
pub const GAIN_HEAD: usize = 4;

/// Entries kept at the end of an abridged gain row.
pub const GAIN_TAIL: usize = 2;

/// A gain K as the table prints it: rows `[k₁, k₂, …]` with four decimals,
/// separated by `; `. With more than [`MAX_GAIN_ENTRIES`] entries each row
/// is abridged, `[k₁, …, k₄, …, kₙ₋₁, kₙ]`, followed by
/// `(m × n; every entry in results.json)`: a table cell is for reading.
pub fn gain_label(k: &[Vec<f64>]) -> String {
    let entries: usize = k.iter().map(Vec::len).sum();
    let abridged = entries > MAX_GAIN_ENTRIES;
    let cell = |v: &f64| format!("{v:.4}");
    let rows = k
        .iter()
        .map(|row| {
            let cells: Vec<String> = if abridged && row.len() > GAIN_HEAD + GAIN_TAIL {
                let head = row[..GAIN_HEAD].iter().map(cell);
                let tail = row[row.len() - GAIN_TAIL..].iter().map(cell);
                head.chain(std::iter::once("…".to_string()))
                    .chain(tail)
                    .collect()
            } else {
                row.iter().map(cell).collect()
            };
            format!("[{}]", cells.join(", "))
        })
        .collect::<Vec<_>>()
        .join("; ");
    if abridged {
        let cols = k.first().map_or(0, Vec::len);
        format!("{rows} ({} × {cols}; every entry in results.json)", k.len())
    } else {
        rows
    }
}

/// A certificate in words, as the report's outcome says it: "proved
/// optimal", "within 3.2 % of optimal" (two significant digits of the gap,
/// rounded up so the words never claim more than is proved), or, with no
/// finite gap, "not proved optimal".
/// `proved` and `gap` are `search.certificate`'s `proved_optimal` and `gap`.
pub fn optimality(proved: bool, gap: Option<f64>) -> String {
    if proved {
        return "proved optimal".to_string();
    }
    match gap {
        Some(g) if g.is_finite() && g > 0.0 => {
            let pct = 100.0 * g;
            let mag = pct.log10().floor() as i32;
            let decimals = (1 - mag).max(0);
            let scale = 10f64.powi(decimals);
            let up = (pct * scale).ceil() / scale;
            format!("within {up:.prec$} % of optimal", prec = decimals as usize)
        }
        Some(_) => "proved optimal".to_string(),
        None => "not proved optimal".to_string(),
    }
}

/// Three significant digits, as the paper prints J (2.24, 4.90, 1.71).
pub fn sig3(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let mag = x.abs().log10().floor() as i32;
    if !(-3..5).contains(&mag) {
        return format!("{x:.2e}");
    }
    let decimals = (2 - mag).max(0) as usize;
    format!("{x:.decimals$}")
}

/// A number of the config as the report prints it: the shortest decimal
/// that reads back as the same f64, plain when 10⁻³ ≤ |x| < 10⁶ (`0.001`,
/// `2700`, `333.3333333333333`), else as mantissa and exponent with the
/// shortest mantissa that does (`7e10`, `-1.71e-10`, `1e6`); 0 is `0`.
///
/// Nothing is rounded, so the printed value is the configured one, and the
/// sign is ASCII `-` so that it can be pasted back into a config.
pub fn config_number(x: f64) -> String {
    if x == 0.0 {
        // −0 too: the sign of a zero means nothing to the reader.
        return "0".to_string();
    }
    // Rust's `{}` and `{:e}` print the shortest round-trip digits; JSON has
    // no NaN or infinity, which would print as `NaN` / `inf`.
    if !x.is_finite() || (1e-3..1e6).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn three_significant_digits() {
        assert_eq!(sig3(2.239152), "2.24");
        assert_eq!(sig3(4.896266), "4.90");
        assert_eq!(sig3(1.707476), "1.71");
        assert_eq!(sig3(12.345), "12.3");
        assert_eq!(sig3(0.012345), "0.0123");
        assert_eq!(sig3(123456.0), "1.23e5");
    }

    #[test]
    fn config_numbers_as_an_engineer_writes_them() {
        let cases: [(f64, &str); 18] = [
            (0.0, "0"),
            (-0.0, "0"),
            (70e9, "7e10"),
            (70_000_000_000.0, "7e10"),
            (-1.71e-10, "-1.71e-10"),
            (1e-3, "0.001"),
            (-1e-3, "-0.001"),
            (0.000_999_9, "9.999e-4"),
            (999_999.0, "999999"),
            (999_999.5, "999999.5"),
            (1e6, "1e6"),
            (-1e6, "-1e6"),
            (1_234_567.0, "1.234567e6"),
            (2700.0, "2700"),
            (0.02, "0.02"),
            (333.333_333_333_333_3, "333.3333333333333"),
            (1e-4, "1e-4"),
            (5e-324, "5e-324"),
        ];
        for (x, text) in cases {
            assert_eq!(config_number(x), text, "{x:?}");
        }
        // Every printed number reads back as the configured one (−0 as 0).
        for (x, _) in cases {
            let back: f64 = config_number(x).parse().unwrap();
            assert_eq!(back, x, "{x:?}");
        }
        assert_eq!(config_number(f64::MAX), "1.7976931348623157e308");
    }
}

#[cfg(test)]
mod gain_tests {
    use super::gain_label;

    #[test]
    fn small_gains_print_whole_big_ones_abridged_with_their_shape() {
        assert_eq!(
            gain_label(&[vec![1.0, -2.5, 0.123_456]]),
            "[1.0000, -2.5000, 0.1235]"
        );
        let four_by_four: Vec<Vec<f64>> = (0..4).map(|i| vec![f64::from(i); 4]).collect();
        assert!(!gain_label(&four_by_four).contains('…'));
        // A 2 × 1000 gain: each row's first four and last two entries.
        let big: Vec<Vec<f64>> = (0..2)
            .map(|i| (0..1000).map(|j| f64::from(i * 1000 + j)).collect())
            .collect();
        assert_eq!(
            gain_label(&big),
            "[0.0000, 1.0000, 2.0000, 3.0000, …, 998.0000, 999.0000]; \
             [1000.0000, 1001.0000, 1002.0000, 1003.0000, …, 1998.0000, 1999.0000] \
             (2 × 1000; every entry in results.json)"
        );
    }
}
