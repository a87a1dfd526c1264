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
//! Numbers are written in Rust's shortest round-trip form: `{:e}`
//! (e.g. `1e-3`, `-2.5617e-5`) for states and forces, plain decimals for t.

use std::fmt::Write as _;

use quell_study::output::Staging;

use crate::{Response, Result, Simulation};

/// The header line (without the newline) for n masses and m actuators.
pub fn header(dof: usize, inputs: usize) -> String {
    let mut cols = vec!["t".to_string()];
    cols.extend((1..=dof).map(|i| format!("q{i}")));
    cols.extend((1..=dof).map(|i| format!("v{i}")));
    cols.extend((1..=inputs).map(|j| format!("u{j}")));
    cols.extend((1..=dof).map(|i| format!("q{i}_open")));
    cols.extend((1..=dof).map(|i| format!("v{i}_open")));
    cols.join(",")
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
    out.push_str(&header(sim.dof, inputs));
    out.push('\n');
    for k in 0..rows {
        let _ = write!(out, "{}", k as f64 * sim.dt);
        for i in 0..states {
            let _ = write!(out, ",{:e}", response.controlled.states[(k, i)]);
        }
        for j in 0..inputs {
            let _ = write!(out, ",{:e}", response.controlled.forces[(k, j)]);
        }
        for i in 0..states {
            let _ = write!(out, ",{:e}", response.uncontrolled.states[(k, i)]);
        }
        out.push('\n');
    }
    out
}

/// Writes one CSV per placement of `sim`; returns the paths written, in order.
pub fn write(staging: &Staging, sim: &Simulation) -> Result<Vec<String>> {
    sim.responses
        .iter()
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
