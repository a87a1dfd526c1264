//! `trajectories/`: every sample of the transients of the placements shown.
//!
//! * `trajectories/<placement>.csv`, one per placement written, the
//!   controlled run (u = −Kx) from x(0). Header (n masses, m = actuators.count):
//!
//!   ```text
//!   t,q1,…,qn,v1,…,vn,u1,…,um
//!   ```
//!
//! * `trajectories/open_loop.csv`, once: the uncontrolled run (u = 0) from
//!   the same x(0), which does not depend on the placement:
//!
//!   ```text
//!   t,q1_open,…,qn_open,v1_open,…,vn_open
//!   ```
//!
//! t in s (t = k·dt, k = 0 … N−1), qᵢ in m, vᵢ = q̇ᵢ in m/s, uⱼ in N (the
//! force of the actuator at the j-th smallest location). For modal models
//! (beams, reduced FE models) the states are the modal coordinates, named
//! `eta1…etar`, `etadot1…etadotr`, and the displacement outputs follow at
//! the end: `w(node 3),…` (m; `w(node 3)_open,…` in open_loop.csv).
//! Files stay proportionate whatever the model ([`crate::WrittenColumns`]):
//! at most 64 displacement outputs, and a model in physical coordinates
//! with more than 64 of them writes q and v of those it writes only
//! (`t,q44,…,q107,v44,…,v107,u1`).
//!
//! Numbers carry the precision a transient computed in f64 supports: 10
//! significant digits of the column's largest |value|. The error of a
//! simulated sample scales with the transient's size, not with the sample,
//! so the last digit written is the peak's 10th: a sample 10⁻⁴ of the peak
//! gets 6 digits, one below half of that last place is `0`. Exponent form
//! without trailing zeros (`1e-3`, `-2.561712345e-5`, `0`) for states and
//! forces, plain decimals for t. results.json keeps full precision.

use std::fmt::Write as _;

use quell_sim::Trajectory;
use quell_study::config::Trajectories;
use quell_study::output::Staging;

use crate::{output_at, Response, Result, Simulation};

/// The open loop's file, written once beside the placements' files.
pub const OPEN_LOOP_FILE: &str = "trajectories/open_loop.csv";

/// The header line (without the newline) of a placement's file for n
/// masses and m actuators.
pub fn header(dof: usize, inputs: usize) -> String {
    columns(dof, inputs, ("q", "v"), "", &[]).join(",")
}

/// The header line (without the newline) of `open_loop.csv` for n masses.
pub fn open_loop_header(dof: usize) -> String {
    columns(dof, 0, ("q", "v"), "_open", &[]).join(",")
}

/// Column names: t, states (named `q`/`v` or `eta`/`etadot`), forces, then
/// the extra outputs, each with `suffix`.
fn columns(
    dof: usize,
    inputs: usize,
    names: (&str, &str),
    suffix: &str,
    outputs: &[String],
) -> Vec<String> {
    let every: Vec<usize> = (0..dof).collect();
    columns_of(&every, inputs, names, suffix, outputs)
}

/// Column names of the coordinates `coordinates` (0-based; named 1-based).
fn columns_of(
    coordinates: &[usize],
    inputs: usize,
    names: (&str, &str),
    suffix: &str,
    outputs: &[String],
) -> Vec<String> {
    let mut cols = vec!["t".to_string()];
    cols.extend(
        coordinates
            .iter()
            .map(|i| format!("{}{}{suffix}", names.0, i + 1)),
    );
    cols.extend(
        coordinates
            .iter()
            .map(|i| format!("{}{}{suffix}", names.1, i + 1)),
    );
    cols.extend((1..=inputs).map(|j| format!("u{j}")));
    cols.extend(outputs.iter().map(|o| format!("{o}{suffix}")));
    cols
}

/// The file's path inside the output folder: `trajectories/<label>.csv`.
pub fn file_name(response: &Response) -> String {
    format!("trajectories/{}.csv", response.label)
}

/// The CSV text of one placement's controlled run: the header, then one
/// row per sample.
pub fn trajectory_csv(sim: &Simulation, response: &Response) -> String {
    table(sim, &response.controlled, "")
}

/// The CSV text of the open loop (u = 0), the same for every placement.
pub fn open_loop_csv(sim: &Simulation, open: &Trajectory) -> String {
    table(sim, open, "_open")
}

/// t, the states, the forces of a controlled run (an open loop's are zero
/// and left out) and the displacement outputs, as [`Simulation::columns`]
/// says (at most [`quell_study::model::MAX_WRITTEN_OUTPUTS`] outputs).
fn table(sim: &Simulation, run: &Trajectory, suffix: &str) -> String {
    let inputs = if suffix.is_empty() {
        run.forces.ncols()
    } else {
        0
    };
    let (coordinates, written) = (&sim.columns.coordinates, &sim.columns.outputs);
    let outputs: Vec<String> = written.iter().map(|&i| sim.labels[i].clone()).collect();
    let names = if sim.modal {
        ("eta", "etadot")
    } else {
        ("q", "v")
    };
    let rows = run.states.nrows();
    // Column-major values, so that each column's peak sets its last place.
    // q (η) of the coordinates, then their v (η̇), which sit n columns on.
    let state_columns = coordinates
        .iter()
        .copied()
        .chain(coordinates.iter().map(|&i| sim.dof + i));
    let mut values: Vec<Vec<f64>> = state_columns
        .map(|j| run.states.col(j).iter().copied().collect())
        .collect();
    values.extend((0..inputs).map(|j| run.forces.col(j).iter().copied().collect()));
    values.extend(written.iter().map(|&i| {
        (0..rows)
            .map(|k| output_at(&sim.displacement, run, i, k))
            .collect()
    }));
    let last: Vec<Option<i32>> = values.iter().map(|c| last_place(c)).collect();

    // ~12 bytes per number.
    let mut out = String::with_capacity((rows + 1) * (1 + values.len()) * 12);
    out.push_str(&columns_of(coordinates, inputs, names, suffix, &outputs).join(","));
    out.push('\n');
    for k in 0..rows {
        let t: f64 = format!("{:.9e}", k as f64 * sim.dt)
            .parse()
            .unwrap_or(f64::NAN);
        let _ = write!(out, "{t}");
        for (column, last) in values.iter().zip(&last) {
            push_number(&mut out, column[k], *last);
        }
        out.push('\n');
    }
    out
}

/// The decimal exponent of the 10th significant digit of the column's
/// largest |value|; `None` for a column of zeros (or of non-finite values).
fn last_place(column: &[f64]) -> Option<i32> {
    let peak = column
        .iter()
        .map(|x| x.abs())
        .filter(|x| x.is_finite())
        .fold(0.0, f64::max);
    (peak > 0.0).then(|| peak.log10().floor() as i32 - 9)
}

/// Appends `,x` rounded at the decimal place 10^`last`, in `{:e}` form
/// with the trailing zeros of the mantissa dropped (`1e-3`, `-2.5617e-5`);
/// `0` when it rounds to zero. Non-finite values are written as Rust prints
/// them (`NaN`, `inf`): a simulation that diverged says so.
fn push_number(out: &mut String, x: f64, last: Option<i32>) {
    out.push(',');
    let (Some(last), true) = (last, x.is_finite() && x != 0.0) else {
        if x.is_finite() {
            out.push('0');
        } else {
            let _ = write!(out, "{x}");
        }
        return;
    };
    let digits = x.abs().log10().floor() as i32 - last + 1;
    if digits < 1 {
        // Below the last place: 0, or one unit of it.
        if x.abs() >= 0.5 * 10f64.powi(last) {
            let _ = write!(out, "{}1e{last}", if x < 0.0 { "-" } else { "" });
        } else {
            out.push('0');
        }
        return;
    }
    let start = out.len();
    let _ = write!(out, "{x:.*e}", (digits - 1) as usize);
    if let Some(e) = out[start..].find('e').map(|e| start + e) {
        let mantissa = out[start..e]
            .trim_end_matches('0')
            .trim_end_matches('.')
            .len();
        out.replace_range(start + mantissa..e, "");
    }
}

/// How many of `sim`'s placements (best first) get a CSV.
pub fn count(sim: &Simulation, which: Trajectories) -> usize {
    match which {
        Trajectories::Shown => sim.responses.len(),
        Trajectories::Best => sim.responses.len().min(1),
        Trajectories::None => 0,
    }
}

/// Writes one CSV per placement of `sim` that `output.trajectories` asks
/// for (`shown`: all of them; `best`: the first, the best; `none`) and,
/// when any is written, [`OPEN_LOOP_FILE`]; returns the paths written, the
/// placements' in order, then the open loop's.
pub fn write(staging: &Staging, sim: &Simulation, which: Trajectories) -> Result<Vec<String>> {
    let shown = &sim.responses[..count(sim, which)];
    let mut written = Vec::with_capacity(shown.len() + 1);
    for r in shown {
        let name = file_name(r);
        staging.write(&name, trajectory_csv(sim, r))?;
        written.push(name);
    }
    if let Some(r) = shown.first() {
        staging.write(OPEN_LOOP_FILE, open_loop_csv(sim, &r.uncontrolled))?;
        written.push(OPEN_LOOP_FILE.to_string());
    }
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn number(x: f64, peak: f64) -> String {
        let mut out = String::new();
        push_number(&mut out, x, last_place(&[peak]));
        out[1..].to_string()
    }

    #[test]
    fn ten_significant_digits_of_the_peak() {
        // Peak 1 mm: the last place is 10⁻¹², the peak's 10th digit.
        let peak = 1e-3;
        let cases = [
            (1e-3, "1e-3"),
            (-2.5617e-5, "-2.5617e-5"),
            (2.0 / 3.0 * 1e-3, "6.66666667e-4"),
            (1.0 / 3.0 * 1e-4, "3.3333333e-5"),
            (1.0 / 3.0 * 1e-8, "3.333e-9"),
            (4.9e-13, "0"),
            (5.1e-13, "1e-12"),
            (-7e-13, "-1e-12"),
            (0.0, "0"),
            (-0.0, "0"),
        ];
        for (x, text) in cases {
            assert_eq!(number(x, peak), text, "{x}");
        }
        assert_eq!(number(-123456789012.0, 123456789012.0), "-1.23456789e11");
        assert_eq!(number(9.9999999999e-7, 9.9999999999e-7), "1e-6");
        // A column of zeros, and a diverged run.
        assert_eq!(number(0.0, 0.0), "0");
        assert_eq!(number(f64::NAN, 1.0), "NaN");
        assert_eq!(number(f64::NEG_INFINITY, 1.0), "-inf");
    }

    #[test]
    fn within_half_a_unit_of_the_last_place() {
        // A decaying oscillation, as a transient: every sample within half
        // a unit of the peak's 10th digit, the peak itself to 10 digits.
        let column: Vec<f64> = (0..2000)
            .map(|k| {
                let t = k as f64 * 1e-3;
                -3.7e-4 * (-5.0 * t).exp() * (40.0 * t).cos()
            })
            .collect();
        let last = last_place(&column).unwrap();
        assert_eq!(last, -13);
        let unit = 10f64.powi(last);
        for &x in &column {
            let mut out = String::new();
            push_number(&mut out, x, Some(last));
            let back: f64 = out[1..].parse().unwrap();
            assert!((back - x).abs() <= 0.5 * unit * (1.0 + 1e-9), "{x}: {out}");
        }
    }

    #[test]
    fn header_layout() {
        assert_eq!(header(2, 1), "t,q1,q2,v1,v2,u1");
        assert_eq!(header(3, 2), "t,q1,q2,q3,v1,v2,v3,u1,u2");
        assert_eq!(open_loop_header(2), "t,q1_open,q2_open,v1_open,v2_open");
    }
}
