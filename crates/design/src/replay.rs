//! A placement's controller replayed on another plant — the validation
//! model with more modes, a sampled plant — written once for both: the
//! loop matrix and the ranked criterion's J of its transient.

use faer::{Mat, MatRef};
use quell_criterion::{Criterion, Design, Transient};
use quell_sim::OutputStats;

use crate::estimator::LqgLoop;
use crate::Result;

/// The loop of the controller on a plant (A_p, B_p) with `big` states:
/// full state Φ = A_p − B_p K S (`select(i)`: the plant state that nominal
/// state i reads); with a filter `lqg` and the plant's sensor rows `c_p`,
/// Φ = [[A_p, −B_p K], [L C_p, A − BK − L C_s]] (the filter keeps its
/// nominal model). Returns Φ and the applied gain G of u = −G z.
pub(crate) fn closed_loop(
    a_p: MatRef<'_, f64>,
    b_p: MatRef<'_, f64>,
    k: MatRef<'_, f64>,
    select: impl Fn(usize) -> usize,
    lqg: Option<(&LqgLoop, MatRef<'_, f64>)>,
) -> (Mat<f64>, Mat<f64>) {
    let (big, n, m) = (a_p.nrows(), k.ncols(), k.nrows());
    let bk = b_p * k;
    match lqg {
        None => {
            let mut phi = a_p.to_owned();
            let mut gain = Mat::zeros(m, big);
            for j in 0..n {
                let s = select(j);
                for i in 0..big {
                    phi[(i, s)] -= bk[(i, j)];
                }
                for i in 0..m {
                    gain[(i, s)] = k[(i, j)];
                }
            }
            (phi, gain)
        }
        Some((l, c_p)) => {
            let lc = &l.kalman.l * c_p;
            let total = big + n;
            let phi = Mat::from_fn(total, total, |i, j| match (i < big, j < big) {
                (true, true) => a_p[(i, j)],
                (true, false) => -bk[(i, j - big)],
                (false, true) => lc[(i - big, j)],
                (false, false) => l.closed_loop[(i - big + n, j - big + n)],
            });
            let gain = Mat::from_fn(m, total, |i, j| if j < big { 0.0 } else { k[(i, j - big)] });
            (phi, gain)
        }
    }
}

/// The ranked criterion (one of the transient) on the loop Φ from z(0),
/// with displacements `c` (over the plant's leading states) and gain G,
/// and the statistics of the `extra` output blocks, all from one
/// simulation.
pub(crate) fn transient_cost(
    ranked: &dyn Criterion,
    phi: MatRef<'_, f64>,
    gain: MatRef<'_, f64>,
    c: MatRef<'_, f64>,
    extra: &[MatRef<'_, f64>],
    z0: &[f64],
    samples: usize,
) -> Result<(f64, Vec<OutputStats>)> {
    let total = phi.nrows();
    let c = widen(c, total);
    let extra: Vec<Mat<f64>> = extra.iter().map(|e| widen(*e, total)).collect();
    let mut blocks = vec![c.as_ref(), gain];
    blocks.extend(extra.iter().map(|e| e.as_ref()));
    let s = quell_sim::output_stats(phi, &blocks, z0, samples)
        .map_err(quell_criterion::CriterionError::from)?;
    let j = score(ranked, s[0], s[1], phi, gain, c.as_ref(), z0, samples)?;
    Ok((j, s[2..].to_vec()))
}

/// `c` (over the leading states) with zero columns up to `total`.
pub(crate) fn widen(c: MatRef<'_, f64>, total: usize) -> Mat<f64> {
    Mat::from_fn(c.nrows(), total, |i, j| {
        if j < c.ncols() {
            c[(i, j)]
        } else {
            0.0
        }
    })
}

/// The ranked criterion (one of the transient) from the statistics of the
/// loop Φ's displacements `c` (Φ's width) and inputs u = −G z.
#[allow(clippy::too_many_arguments)]
pub(crate) fn score(
    ranked: &dyn Criterion,
    displacement: OutputStats,
    input: OutputStats,
    phi: MatRef<'_, f64>,
    gain: MatRef<'_, f64>,
    c: MatRef<'_, f64>,
    z0: &[f64],
    samples: usize,
) -> Result<f64> {
    let transient = Transient {
        displacement,
        input,
    };
    let empty = Mat::<f64>::zeros(0, 0);
    let design = Design {
        closed_loop: phi,
        gain,
        riccati: empty.as_ref(),
        continuous_a: empty.as_ref(),
        continuous_b: empty.as_ref(),
        initial_state: z0,
        samples,
        displacements: c,
        noise: None,
    };
    Ok(ranked.of_transient(&transient, &design)?)
}
