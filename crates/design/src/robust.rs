//! Robust evaluation: each placement's nominal controller (K, and L with an
//! estimator) run on sampled plants, the same samples for every placement
//! (common random numbers), and the statistics of J over them.
//!
//! A sample is a continuous model (A_s, B_s) of the structure with every
//! location, in the nominal model's coordinates and outputs; it is
//! discretised once per study. Per placement and sample the loop is
//!
//! ```text
//!     full state:  Φ = A_s − B_s K,
//!     LQG:         Φ = [[A_s, −B_s K], [L C_s, A − BK − L C_s]]   (the filter keeps its nominal model),
//! ```
//!
//! from the nominal x(0) (x̂(0) = 0), scored by the ranked criterion (a
//! criterion of the transient). A sample whose loop has ρ ≥ 1 is unstable:
//! `worst` is then `None` and the mean and quantile are over the stable
//! samples.

use faer::{Mat, MatRef};
use quell_criterion::{Criterion, Sense};
use quell_linalg::{spectral_radius, zoh, StateSpace};

use crate::estimator::LqgLoop;
use crate::replay;
use crate::{DesignError, Result};

/// The statistic a robust search ranks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RobustStatistic {
    /// The mean J over the stable samples.
    Mean,
    /// The worst J (`None`, never best, when a sample is unstable).
    Worst,
    /// The q-quantile of J over the stable samples (linear interpolation).
    Quantile(f64),
}

/// The sampled plants and the statistic to rank by.
#[derive(Debug, Clone, PartialEq)]
pub struct Uncertainty {
    /// One continuous model per sample (A_s, B_s with every location; C is
    /// not read: the outputs are the nominal model's).
    pub plants: Vec<StateSpace>,
    /// What the search ranks; `None`: statistics only, the nominal J ranks.
    pub rank: Option<RobustStatistic>,
}

/// J over the samples of one placement.
#[derive(Debug, Clone, PartialEq)]
pub struct RobustStats {
    /// J on the nominal model.
    pub nominal: f64,
    /// The mean over the stable samples; `None` if none is stable.
    pub mean: Option<f64>,
    /// The worst J; `None` when a sample is unstable.
    pub worst: Option<f64>,
    /// The 90 % quantile over the stable samples (NumPy's linear
    /// interpolation); `None` if none is stable.
    pub quantile_90: Option<f64>,
    /// The stable samples' share.
    pub stable_fraction: f64,
    /// J of every sample, `None` where its loop is unstable.
    pub samples: Vec<Option<f64>>,
}

/// The sampled plants discretised once.
#[derive(Debug, Clone)]
pub(crate) struct Prepared {
    plants: Vec<(Mat<f64>, Mat<f64>)>,
    pub(crate) rank: Option<RobustStatistic>,
}

impl Uncertainty {
    /// Checks the samples against the nominal model and discretises them;
    /// errors name `uncertainty`.
    pub(crate) fn prepare(
        self,
        states: usize,
        locations: usize,
        ranked: &dyn Criterion,
        dt: f64,
    ) -> Result<Prepared> {
        let invalid = |field, rule: String| DesignError::Invalid { field, rule };
        if self.plants.is_empty() {
            return Err(invalid("uncertainty.samples", "must be ≥ 1, got 0".into()));
        }
        if !ranked.uses_transient() {
            return Err(invalid(
                "uncertainty",
                format!(
                    "the ranked criterion `{}` is not a criterion of the transient; robust \
                     evaluation simulates each sample (sum_abs_displacement, …)",
                    ranked.name()
                ),
            ));
        }
        if let Some(RobustStatistic::Quantile(q)) = self.rank {
            if !(0.0..=1.0).contains(&q) {
                return Err(invalid(
                    "robust.quantile",
                    format!("must be in [0, 1], got {q}"),
                ));
            }
        }
        let plants = self
            .plants
            .iter()
            .map(|p| {
                if p.states() != states || p.inputs() != locations {
                    return Err(invalid(
                        "uncertainty",
                        format!(
                            "a sample must have the model's {states} states and {locations} locations, got {} and {}",
                            p.states(),
                            p.inputs()
                        ),
                    ));
                }
                let (a, gamma) = zoh(p.a.as_ref(), Mat::<f64>::identity(states, states).as_ref(), dt)?;
                let b = &gamma * &p.b;
                Ok((a, b))
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(Prepared {
            plants,
            rank: self.rank,
        })
    }
}

impl Prepared {
    /// The statistics of one placement: gain K, its nominal J, the LQG
    /// loop when the design has an estimator, the nominal outputs C and x(0).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn evaluate(
        &self,
        ranked: &dyn Criterion,
        k: MatRef<'_, f64>,
        locations: &[usize],
        lqg: Option<&LqgLoop>,
        nominal: f64,
        outputs: MatRef<'_, f64>,
        x0: &[f64],
        samples: usize,
    ) -> Result<RobustStats> {
        let (n, m) = (k.ncols(), locations.len());
        let mut js = Vec::with_capacity(self.plants.len());
        for (a, b_all) in &self.plants {
            let b = Mat::from_fn(n, m, |i, j| b_all[(i, locations[j] - 1)]);
            // The sensors keep their rows: a sample changes frequencies,
            // damping and actuator gains, not what a sensor reads.
            let (phi, gain) = replay::closed_loop(
                a.as_ref(),
                b.as_ref(),
                k,
                |i| i,
                lqg.map(|l| (l, l.sensors.as_ref())),
            );
            let rho = spectral_radius("a sample's loop", phi.as_ref())?;
            if rho.is_nan() || rho >= 1.0 {
                js.push(None);
                continue;
            }
            let mut z0 = x0.to_vec();
            z0.resize(phi.nrows(), 0.0);
            let (j, _) = replay::transient_cost(
                ranked,
                phi.as_ref(),
                gain.as_ref(),
                outputs,
                &[],
                &z0,
                samples,
            )?;
            js.push(Some(j));
        }
        Ok(statistics(nominal, js, ranked.sense()))
    }
}

/// The statistics of per-sample J (`None`: unstable), in the criterion's sense.
pub fn statistics(nominal: f64, samples: Vec<Option<f64>>, sense: Sense) -> RobustStats {
    let mut stable: Vec<f64> = samples.iter().flatten().copied().collect();
    stable.sort_by(|a, b| a.total_cmp(b));
    let count = samples.len().max(1) as f64;
    let all_stable = stable.len() == samples.len();
    let worst = match sense {
        Sense::Minimise => stable.last(),
        Sense::Maximise => stable.first(),
    };
    RobustStats {
        nominal,
        mean: (!stable.is_empty()).then(|| stable.iter().sum::<f64>() / stable.len() as f64),
        worst: worst.copied().filter(|_| all_stable),
        quantile_90: quantile(&stable, 0.9),
        stable_fraction: stable.len() as f64 / count,
        samples,
    }
}

/// The q-quantile of sorted values by linear interpolation (NumPy's
/// default, `numpy.quantile`): position q·(n − 1), interpolated from the
/// nearer neighbour as NumPy's `_lerp` does.
pub fn quantile(sorted: &[f64], q: f64) -> Option<f64> {
    let last = sorted.len().checked_sub(1)?;
    let pos = q * last as f64;
    let lo = pos.floor() as usize;
    let hi = (lo + 1).min(last);
    let t = pos - lo as f64;
    let (a, b) = (sorted[lo], sorted[hi]);
    // NumPy's lerp: from the nearer end, so that t = 1 gives b exactly.
    Some(if t >= 0.5 {
        b - (b - a) * (1.0 - t)
    } else {
        a + (b - a) * t
    })
}

impl RobustStats {
    /// The statistic the search ranks; `None` when it does not exist
    /// (an unstable sample under `Worst`, no stable sample).
    pub fn ranked(&self, statistic: RobustStatistic) -> Option<f64> {
        match statistic {
            RobustStatistic::Mean => self.mean,
            RobustStatistic::Worst => self.worst,
            RobustStatistic::Quantile(q) => {
                let mut s: Vec<f64> = self.samples.iter().flatten().copied().collect();
                s.sort_by(|a, b| a.total_cmp(b));
                quantile(&s, q)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    /// numpy.quantile([1, 2, 3, 4], 0.9) = 3.7, of [5] = 5.
    #[test]
    fn quantile_is_numpys_linear() {
        assert_eq!(quantile(&[1.0, 2.0, 3.0, 4.0], 0.9), Some(3.7));
        assert_eq!(quantile(&[5.0], 0.9), Some(5.0));
        assert_eq!(quantile(&[], 0.9), None);
        let s = statistics(1.0, vec![Some(2.0), None, Some(4.0)], Sense::Minimise);
        assert_eq!((s.mean, s.worst), (Some(3.0), None));
        assert!((s.stable_fraction - 2.0 / 3.0).abs() < 1e-15);
        assert_eq!(s.ranked(RobustStatistic::Quantile(0.5)), Some(3.0));
    }
}
