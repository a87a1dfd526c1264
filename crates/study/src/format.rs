//! How a study prints its numbers and placements: J to three significant
//! digits (as the paper does), gains to four decimals, placements as `2+5`.

/// "3" or "2+5".
pub fn placement_label(locations: &[usize]) -> String {
    locations
        .iter()
        .map(usize::to_string)
        .collect::<Vec<_>>()
        .join("+")
}

/// A gain K as the table prints it: rows `[k₁, k₂, …]` with four decimals,
/// separated by `; `.
pub fn gain_label(k: &[Vec<f64>]) -> String {
    k.iter()
        .map(|row| {
            let cells: Vec<String> = row.iter().map(|v| format!("{v:.4}")).collect();
            format!("[{}]", cells.join(", "))
        })
        .collect::<Vec<_>>()
        .join("; ")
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
}
