//! `trajectories/<placement>.csv`: every sample of the controlled and the
//! uncontrolled transient.
//!
//! Header (n masses, m = actuators.count):
//!
//! ```text
//! t,q1,…,qn,v1,…,vn,u1,…,um,q1_open,…,qn_open,v1_open,…,vn_open
//! ```
//!
//! t in s (t = k·dt, k = 0 … N−1), qᵢ in m, vᵢ = q̇ᵢ in m/s, uⱼ in N (the
//! force of the actuator at the j-th smallest location, u = −Kx). The
//! `_open` columns are the uncontrolled run (u = 0) from the same x(0).
//! For modal models (beams, reduced FE models) the states are the modal
//! coordinates, named `eta1…etar`, `etadot1…etadotr`, and the displacement
//! outputs follow at the end, controlled then uncontrolled: `w(node 3),…,
//! w(node 3)_open,…` (m).
//! Numbers carry 10 significant digits, the precision a transient computed
//! in f64 over many steps supports (results.json keeps full precision):
//! `{:e}` without trailing zeros (e.g. `1e-3`, `-2.561712345e-5`) for
//! states and forces, plain decimals for t.

use std::fmt::Write as _;

use quell_study::config::Trajectories;
use quell_study::output::Staging;

use crate::{output_at, Response, Result, Simulation};

/// The header line (without the newline) for n masses and m actuators.
pub fn header(dof: usize, inputs: usize) -> String {
    columns(dof, inputs, ("q", "v"), &[]).join(",")
}

/// Column names: t, states (named `q`/`v` or `eta`/`etadot`), forces, the
/// open-loop states, then the extra outputs controlled and open.
fn columns(dof: usize, inputs: usize, names: (&str, &str), outputs: &[String]) -> Vec<String> {
    let states = |suffix: &str| {
        (1..=dof)
            .map(move |i| format!("{}{i}{suffix}", names.0))
            .chain((1..=dof).map(move |i| format!("{}{i}{suffix}", names.1)))
            .collect::<Vec<_>>()
    };
    let mut cols = vec!["t".to_string()];
    cols.extend(states(""));
    cols.extend((1..=inputs).map(|j| format!("u{j}")));
    cols.extend(states("_open"));
    cols.extend(outputs.iter().cloned());
    cols.extend(outputs.iter().map(|o| format!("{o}_open")));
    cols
}

/// The file's path inside the output folder: `trajectories/<label>.csv`.
pub fn file_name(response: &Response) -> String {
    format!("trajectories/{}.csv", response.label)
}

/// The CSV text of one placement: the header, then one row per sample.
pub fn trajectory_csv(sim: &Simulation, response: &Response) -> String {
    let states = 2 * sim.dof;
    let inputs = response.controlled.forces.ncols();
    let rows = response.controlled.states.nrows();
    // ~14 bytes per number.
    let mut out = String::with_capacity((rows + 1) * (1 + 2 * states + inputs) * 14);
    let outputs: &[String] = if sim.modal { &sim.labels } else { &[] };
    let names = if sim.modal {
        ("eta", "etadot")
    } else {
        ("q", "v")
    };
    out.push_str(&columns(sim.dof, inputs, names, outputs).join(","));
    out.push('\n');
    for k in 0..rows {
        let t: f64 = format!("{:.9e}", k as f64 * sim.dt)
            .parse()
            .unwrap_or(f64::NAN);
        let _ = write!(out, "{t}");
        for i in 0..states {
            push_number(&mut out, response.controlled.states[(k, i)]);
        }
        for j in 0..inputs {
            push_number(&mut out, response.controlled.forces[(k, j)]);
        }
        for i in 0..states {
            push_number(&mut out, response.uncontrolled.states[(k, i)]);
        }
        for t in [&response.controlled, &response.uncontrolled] {
            for i in 0..outputs.len() {
                push_number(&mut out, output_at(&sim.displacement, t, i, k));
            }
        }
        out.push('\n');
    }
    out
}

/// Appends `,x` with 10 significant digits in `{:e}` form, trailing zeros of
/// the mantissa dropped (`1e-3`, `-2.5617e-5`).
fn push_number(out: &mut String, x: f64) {
    out.push(',');
    let start = out.len();
    let _ = write!(out, "{x:.9e}");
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
/// for (`shown`: all of them; `best`: the first, the best; `none`); returns
/// the paths written, in order.
pub fn write(staging: &Staging, sim: &Simulation, which: Trajectories) -> Result<Vec<String>> {
    sim.responses
        .iter()
        .take(count(sim, which))
        .map(|r| {
            let name = file_name(r);
            staging.write(&name, trajectory_csv(sim, r))?;
            Ok(name)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ten_significant_digits() {
        let cases = [
            (1e-3, "1e-3"),
            (-2.5617e-5, "-2.5617e-5"),
            (0.0, "0e0"),
            (1.0 / 3.0, "3.333333333e-1"),
            (-123456789012.0, "-1.23456789e11"),
            (9.9999999999e-7, "1e-6"),
        ];
        for (x, text) in cases {
            let mut out = String::new();
            push_number(&mut out, x);
            assert_eq!(out, format!(",{text}"), "{x}");
            let back: f64 = out[1..].parse().unwrap();
            assert!((back - x).abs() <= 5e-10 * x.abs(), "{x}");
        }
    }

    #[test]
    fn header_layout() {
        assert_eq!(
            header(2, 1),
            "t,q1,q2,v1,v2,u1,q1_open,q2_open,v1_open,v2_open"
        );
        assert_eq!(
            header(3, 2),
            "t,q1,q2,q3,v1,v2,v3,u1,u2,q1_open,q2_open,q3_open,v1_open,v2_open,v3_open"
        );
    }
}
