//! Spillover validation: each placement's controller, designed on the kept
//! modes, run on the same structure with more modes.
//!
//! The validation model x_v = [η_v; η̇_v] (2N states, N > r) has the nominal
//! model's r modes as its first r coordinates. The actuators drive every
//! validation mode (control spillover) and the sensors see every one
//! (observation spillover); the controller knows only its own r:
//!
//! ```text
//!     full state:  x_v(k+1) = (A_v − B_v K S) x_v(k),   S x_v = [η_1…r; η̇_1…r],
//!     LQG:         z = [x_v; x̂],  Φ = [[A_v, −B_v K], [L C_s,v, A − BK − L C_s]].
//! ```
//!
//! The ranked criterion (a criterion of the transient) scores the
//! validation loop's physical displacements from the same physical x(0);
//! `residual_share` = Σ|w_added| / (Σ|w_kept| + Σ|w_added|), the part of
//! Σ|w| carried by the added modes' contributions, all from one simulation.
//!
//! With modal damping A_v is block diagonal, one 2×2 block per mode (checked
//! entry by entry when the model is prepared; otherwise the dense loop is
//! simulated). The added modes are then decoupled 2×2 recursions driven by
//! u and, with a filter, seen through the sensors:
//! [`quell_sim::coupled_output_stats`] simulates the small loop (the kept
//! modes, and x̂) with them at a fraction of the dense loop's cost. With
//! full state the loop is block triangular as well (the controller reads
//! only kept modes, which no added mode drives), so its spectral radius is
//! max(ρ(A_kept − B_kept K), the added modes' own, fixed per study): no
//! 2N × 2N eigensolve. With a filter the added modes feed back through the
//! sensors, and ρ is that of the whole loop.

use faer::{Mat, MatRef};
use quell_criterion::Criterion;
use quell_linalg::{spectral_radius, zoh, StateSpace};

use quell_sim::{coupled_output_stats, CoupledLoop, CoupledOutput, OutputStats};

use crate::estimator::{LqgLoop, Sensors};
use crate::replay;
use crate::{DesignError, Result};

/// The structure with more modes, as the designer's caller builds it.
#[derive(Debug, Clone, PartialEq)]
pub struct Validation {
    /// ẋ_v = A_c x_v + B_c u with every location, y = C x_v the displacement
    /// outputs (the same outputs as the nominal model's), x_v = [η_v; η̇_v].
    pub model: StateSpace,
    /// x_v(0): the nominal x(0)'s physical state on the validation model.
    pub initial_state: Vec<f64>,
    /// The sensors on the validation model (the same kind and places as the
    /// estimator's), for an LQG design.
    pub sensors: Option<Sensors>,
    /// Whether the search ranks by the validation cost (`rank_by`).
    pub rank: bool,
}

/// What a placement's validation gives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Validated {
    /// ρ of the validation loop < 1.
    pub stable: bool,
    /// ρ of the validation loop.
    pub spectral_radius: f64,
    /// The ranked criterion on the validation loop; `None` when unstable.
    pub cost: Option<f64>,
    /// Σ|w_added| / (Σ|w_kept| + Σ|w_added|); `None` when unstable.
    pub residual_share: Option<f64>,
}

/// A validation model discretised once.
#[derive(Debug, Clone)]
pub(crate) struct Prepared {
    a: Mat<f64>,
    b: Mat<f64>,
    /// [D_v 0], [D_kept 0], [D_added 0] (outputs × 2N).
    c: Mat<f64>,
    kept: Mat<f64>,
    added: Mat<f64>,
    sensors: Option<Sensors>,
    x0: Vec<f64>,
    /// N coordinates of the validation model, r of the nominal one.
    big: usize,
    small: usize,
    /// The added modes' own 2×2 blocks when A_v is block diagonal by mode.
    modes: Option<AddedModes>,
    pub(crate) rank: bool,
}

/// The added modes of a validation model whose A_v is block diagonal by
/// mode: mode r + i is the pair of states (r + i, N + r + i).
#[derive(Debug, Clone)]
struct AddedModes {
    /// Mode r + i's block of A_v, row-major.
    blocks: Vec<[f64; 4]>,
    /// ρ of all of them (of A_v's added block).
    spectral_radius: f64,
}

impl AddedModes {
    /// The blocks of A_v (2N × 2N, x_v = [η; η̇]) when every entry outside
    /// the modes' own 2×2 blocks is zero, else `None`.
    fn of(a: MatRef<'_, f64>, big: usize, small: usize) -> Result<Option<Self>> {
        let mode = |s: usize| s % big;
        let coupled =
            (0..2 * big).any(|j| (0..2 * big).any(|i| mode(i) != mode(j) && a[(i, j)] != 0.0));
        if coupled {
            return Ok(None);
        }
        let mut rho = 0.0f64;
        let blocks = (small..big)
            .map(|m| {
                let (p, v) = (m, big + m);
                let block = [a[(p, p)], a[(p, v)], a[(v, p)], a[(v, v)]];
                let b = Mat::from_fn(2, 2, |i, j| block[2 * i + j]);
                rho = rho.max(spectral_radius("an added mode", b.as_ref())?);
                Ok(block)
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(Some(Self {
            blocks,
            spectral_radius: rho,
        }))
    }
}

impl Validation {
    /// Checks it against the nominal model (`states` = 2r, `locations`,
    /// its displacement outputs `outputs`) and discretises at `dt`; errors
    /// name `validation`.
    pub(crate) fn prepare(
        self,
        states: usize,
        locations: usize,
        outputs: usize,
        ranked: &dyn Criterion,
        dt: f64,
    ) -> Result<Prepared> {
        let invalid = |rule: String| DesignError::Invalid {
            field: "validation",
            rule,
        };
        let m = &self.model;
        let (big2, small2) = (m.states(), states);
        if big2 <= small2 || big2 % 2 != 0 {
            return Err(invalid(format!(
                "the validation model must have more modes than the design's {} (got {} states)",
                small2 / 2,
                big2
            )));
        }
        if m.inputs() != locations || m.c.nrows() != outputs {
            return Err(invalid(format!(
                "the validation model must have the design's {locations} locations and {outputs} \
                 displacement outputs, got {} and {}",
                m.inputs(),
                m.c.nrows()
            )));
        }
        if self.initial_state.len() != big2 {
            return Err(invalid(format!(
                "x(0) needs {big2} entries on the validation model, got {}",
                self.initial_state.len()
            )));
        }
        if !ranked.uses_transient() {
            return Err(invalid(format!(
                "the ranked criterion `{}` is not a criterion of the transient; validation \
                 scores the validation loop's displacements (sum_abs_displacement, …)",
                ranked.name()
            )));
        }
        let (big, small) = (big2 / 2, small2 / 2);
        let (a, gamma) = zoh(m.a.as_ref(), Mat::<f64>::identity(big2, big2).as_ref(), dt)?;
        let b = &gamma * &m.b;
        let split = |keep: bool| {
            Mat::from_fn(m.c.nrows(), big2, |i, j| {
                let mode = j % big;
                if j < big && (mode < small) == keep {
                    m.c[(i, j)]
                } else {
                    0.0
                }
            })
        };
        let modes = AddedModes::of(a.as_ref(), big, small)?;
        Ok(Prepared {
            modes,
            kept: split(true),
            added: split(false),
            c: m.c.clone(),
            a,
            b,
            sensors: self.sensors,
            x0: self.initial_state,
            big,
            small,
            rank: self.rank,
        })
    }
}

impl Prepared {
    /// Whether the sensors on the validation model are given.
    pub(crate) fn has_sensors(&self) -> bool {
        self.sensors.is_some()
    }

    /// The validation of one placement: gain K (m × 2r), and the LQG loop
    /// when the design has an estimator.
    pub(crate) fn validate(
        &self,
        ranked: &dyn Criterion,
        k: MatRef<'_, f64>,
        locations: &[usize],
        lqg: Option<&LqgLoop>,
        samples: usize,
    ) -> Result<Validated> {
        let (big, small) = (self.big, self.small);
        let n_v = 2 * big;
        // State i of the nominal model is validation state sel(i).
        let sel = |i: usize| if i < small { i } else { big + i - small };
        let m = locations.len();
        let b = Mat::from_fn(n_v, m, |i, j| self.b[(i, locations[j] - 1)]);
        let rows = match (&self.sensors, lqg) {
            (_, None) => None,
            (Some(Sensors::Collocated(r)), Some(_)) => {
                Some(Mat::from_fn(m, n_v, |i, j| r[(locations[i] - 1, j)]))
            }
            (Some(Sensors::Fixed(r)), Some(_)) => Some(r.clone()),
            (None, Some(_)) => {
                return Err(DesignError::Invalid {
                    field: "validation",
                    rule: "an LQG design's validation needs the sensors on the validation model"
                        .into(),
                })
            }
        };
        let (phi, gain) = replay::closed_loop(
            self.a.as_ref(),
            b.as_ref(),
            k,
            sel,
            lqg.zip(rows.as_ref().map(|r| r.as_ref())),
        );
        let mut x0 = self.x0.clone();
        x0.resize(phi.nrows(), 0.0);
        let split = self.modes.as_ref().map(|modes| {
            Split::of(
                modes,
                phi.as_ref(),
                gain.as_ref(),
                b.as_ref(),
                lqg.zip(rows.as_ref()),
                (big, small),
            )
        });
        let rho = match (&split, &self.modes) {
            // Block triangular: the kept loop's ρ and the added modes' own.
            (Some(split), Some(modes)) if lqg.is_none() => {
                spectral_radius("the validation loop", split.phi.as_ref())?
                    .max(modes.spectral_radius)
            }
            _ => spectral_radius("the validation loop", phi.as_ref())?,
        };
        if rho.is_nan() || rho >= 1.0 {
            return Ok(Validated {
                stable: false,
                spectral_radius: rho,
                cost: None,
                residual_share: None,
            });
        }
        let c = replay::widen(self.c.as_ref(), phi.nrows());
        let s = match (&split, &self.modes) {
            (Some(split), Some(modes)) => split.stats(
                modes,
                [c.as_ref(), self.kept.as_ref(), self.added.as_ref()],
                &x0,
                samples,
            )?,
            _ => {
                let kept = replay::widen(self.kept.as_ref(), phi.nrows());
                let added = replay::widen(self.added.as_ref(), phi.nrows());
                quell_sim::output_stats(
                    phi.as_ref(),
                    &[c.as_ref(), gain.as_ref(), kept.as_ref(), added.as_ref()],
                    &x0,
                    samples,
                )
                .map_err(quell_criterion::CriterionError::from)?
            }
        };
        let cost = replay::score(
            ranked,
            s[0],
            s[1],
            phi.as_ref(),
            gain.as_ref(),
            c.as_ref(),
            &x0,
            samples,
        )?;
        let whole = s[2].sum_abs + s[3].sum_abs;
        Ok(Validated {
            stable: true,
            spectral_radius: rho,
            cost: Some(cost),
            residual_share: Some(if whole > 0.0 {
                s[3].sum_abs / whole
            } else {
                0.0
            }),
        })
    }
}

/// A validation loop (dense Φ on [x_v] or [x_v; x̂]) split into its core —
/// the kept modes' states, then x̂ — and the added modes it drives through
/// u and, with a filter, sees through the sensors.
struct Split {
    /// The core's states in the dense loop.
    core: Vec<usize>,
    /// The added modes' state pairs in the dense loop.
    pairs: Vec<usize>,
    /// Φ[core, core].
    phi: Mat<f64>,
    /// G[:, core] (u = −G z) and −B_v[pairs]: Φ[pairs, core] = −B_v[pairs] G[:, core].
    drive: (Mat<f64>, Mat<f64>),
    /// C_s,v[:, pairs] and [0; L]: Φ[core, pairs] = [0; L] C_s,v[:, pairs].
    feedback: Option<(Mat<f64>, Mat<f64>)>,
}

impl Split {
    /// The split of `phi` (its gain `gain`, the placement's B_v `b`, the
    /// filter and its sensor rows on the validation model).
    fn of(
        modes: &AddedModes,
        phi: MatRef<'_, f64>,
        gain: MatRef<'_, f64>,
        b: MatRef<'_, f64>,
        lqg: Option<(&LqgLoop, &Mat<f64>)>,
        (big, small): (usize, usize),
    ) -> Self {
        let n_v = 2 * big;
        let mut core: Vec<usize> = (0..2 * small)
            .map(|i| if i < small { i } else { big + i - small })
            .collect();
        core.extend(n_v..phi.nrows());
        let pairs: Vec<usize> = (0..modes.blocks.len())
            .flat_map(|i| [small + i, big + small + i])
            .collect();
        let pick = |m: MatRef<'_, f64>, rows: &[usize], cols: &[usize]| {
            Mat::from_fn(rows.len(), cols.len(), |i, j| m[(rows[i], cols[j])])
        };
        let all_inputs: Vec<usize> = (0..gain.nrows()).collect();
        let e = Mat::from_fn(gain.nrows(), core.len(), |i, j| gain[(i, core[j])]);
        let f = -pick(b, &pairs, &all_inputs);
        let feedback = lqg.map(|(l, rows)| {
            let sensors: Vec<usize> = (0..rows.nrows()).collect();
            let s = pick(rows.as_ref(), &sensors, &pairs);
            let filter = &l.kalman.l;
            let kept = 2 * small;
            let t = Mat::from_fn(core.len(), sensors.len(), |i, j| {
                if i < kept {
                    0.0
                } else {
                    filter[(i - kept, j)]
                }
            });
            (s, t)
        });
        Self {
            phi: pick(phi, &core, &core),
            core,
            pairs,
            drive: (e, f),
            feedback,
        }
    }

    /// The statistics of the displacements `c` (over the dense loop),
    /// the inputs, the kept modes' part `kept` and the added modes' part
    /// `added` of the displacements (both over the validation states).
    fn stats(
        &self,
        modes: &AddedModes,
        [c, kept, added]: [MatRef<'_, f64>; 3],
        z0: &[f64],
        samples: usize,
    ) -> Result<Vec<OutputStats>> {
        let part = |m: MatRef<'_, f64>, states: &[usize]| {
            Mat::from_fn(m.nrows(), states.len(), |i, j| {
                if states[j] < m.ncols() {
                    m[(i, states[j])]
                } else {
                    0.0
                }
            })
        };
        let (c_core, c_modes) = (part(c, &self.core), part(c, &self.pairs));
        let kept_core = part(kept, &self.core);
        let added_modes = part(added, &self.pairs);
        let system = CoupledLoop {
            phi: self.phi.as_ref(),
            modes: &modes.blocks,
            drive: (self.drive.0.as_ref(), self.drive.1.as_ref()),
            feedback: self
                .feedback
                .as_ref()
                .map(|(s, t)| (s.as_ref(), t.as_ref())),
        };
        let blocks = [
            CoupledOutput {
                core: Some(c_core.as_ref()),
                modes: Some(c_modes.as_ref()),
            },
            CoupledOutput {
                core: Some(self.drive.0.as_ref()),
                modes: None,
            },
            CoupledOutput {
                core: Some(kept_core.as_ref()),
                modes: None,
            },
            CoupledOutput {
                core: None,
                modes: Some(added_modes.as_ref()),
            },
        ];
        let x0: Vec<f64> = self.core.iter().map(|&i| z0[i]).collect();
        let m0: Vec<f64> = self.pairs.iter().map(|&i| z0[i]).collect();
        Ok(coupled_output_stats(&system, &blocks, &x0, &m0, samples)
            .map_err(quell_criterion::CriterionError::from)?)
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;
    use crate::estimator::Estimator;
    use quell_criterion::SumAbsDisplacement;
    use quell_lqr::{dlqr_with, DareOptions, Weights};

    /// A seeded pseudo-random number in [−1, 1) (a 64-bit LCG).
    struct Lcg(u64);
    impl Lcg {
        fn next(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (self.0 >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        }
    }

    /// Modes ω_i = 10·(i + 1)^1.7, ζ_i ∈ [0.002, 0.02], `locations`
    /// random input rows, 5 displacement outputs; the first `modes` of them.
    fn modal(
        rng: &mut Lcg,
        big: usize,
        locations: usize,
    ) -> (Vec<f64>, Vec<f64>, Mat<f64>, Mat<f64>) {
        let omega: Vec<f64> = (0..big)
            .map(|i| 10.0 * ((i + 1) as f64).powf(1.7))
            .collect();
        let zeta: Vec<f64> = (0..big).map(|_| 0.011 + 0.009 * rng.next()).collect();
        let b = Mat::from_fn(big, locations, |_, _| rng.next());
        let d = Mat::from_fn(5, big, |_, _| 1e-2 * rng.next());
        (omega, zeta, b, d)
    }

    fn state_space(o: &[f64], z: &[f64], b: MatRef<'_, f64>, d: MatRef<'_, f64>) -> StateSpace {
        let r = o.len();
        let a = Mat::from_fn(2 * r, 2 * r, |i, j| match (i < r, j < r) {
            (true, false) => f64::from(u8::from(j - r == i)),
            (false, true) if i - r == j => -o[j] * o[j],
            (false, false) if i == j => -2.0 * z[j - r] * o[j - r],
            _ => 0.0,
        });
        let bm = Mat::from_fn(
            2 * r,
            b.ncols(),
            |i, j| if i < r { 0.0 } else { b[(i - r, j)] },
        );
        let cm = Mat::from_fn(d.nrows(), 2 * r, |i, j| if j < r { d[(i, j)] } else { 0.0 });
        StateSpace::new(a, bm, cm).unwrap()
    }

    /// The split loop (the added modes as 2×2 recursions, ρ from the
    /// kept loop with full state) against the dense 2N-state loop it
    /// replaces, on seeded modal models, full state and LQG with
    /// non-collocated sensors (observation spillover), stable and not.
    #[test]
    fn the_split_loop_gives_the_dense_loops_numbers() {
        let (dt, samples, locations) = (1e-3, 2000, 3);
        let mut unstable = 0;
        for seed in 0..6u64 {
            let mut rng = Lcg(seed + 1);
            let (big, small) = (12 + seed as usize, 3);
            let (o, z, b, d) = modal(&mut rng, big, locations);
            let nominal = state_space(
                &o[..small],
                &z[..small],
                b.subrows(0, small),
                d.subcols(0, small),
            );
            let full = state_space(&o, &z, b.as_ref(), d.as_ref());
            let (a, gamma) =
                zoh(nominal.a.as_ref(), Mat::<f64>::identity(6, 6).as_ref(), dt).unwrap();
            let place = [1 + seed as usize % 3, 1 + (seed as usize + 1) % 3];
            let bp = Mat::from_fn(6, 2, |i, j| (&gamma * &nominal.b)[(i, place[j] - 1)]);
            let q = Mat::from_fn(6, 6, |i, j| {
                if i != j {
                    0.0
                } else if i < small {
                    o[i] * o[i]
                } else {
                    1.0
                }
            });
            let r = Mat::from_fn(2, 2, |i, j| {
                if i == j {
                    1e-3 * (1.0 + seed as f64)
                } else {
                    0.0
                }
            });
            let options = DareOptions::default();
            let lqr = dlqr_with(
                a.as_ref(),
                bp.as_ref(),
                &Weights::new(q.as_ref(), r.as_ref()).unwrap(),
                &options,
            )
            .unwrap();
            // Displacement sensors at two outputs' places: they see every mode.
            let sensors = |n: usize, modes: usize| {
                Mat::from_fn(2, 2 * n, |i, j| {
                    if j < n.min(modes) {
                        d[(2 * i + 1, j)]
                    } else {
                        0.0
                    }
                })
            };
            let mut x0_big = vec![0.0; 2 * big];
            for (i, x) in x0_big.iter_mut().take(big).enumerate() {
                *x = 1e-3 / (1.0 + i as f64);
            }
            let mut x0 = x0_big[..small].to_vec();
            x0.resize(6, 0.0);
            for lqg in [false, true] {
                let filter = lqg.then(|| {
                    let noise = Mat::from_fn(6, 3, |i, j| {
                        if i >= small {
                            gamma[(i, small + j)]
                        } else {
                            0.0
                        }
                    });
                    Estimator {
                        sensors: Sensors::Fixed(sensors(small, small)),
                        process_noise: noise.clone(),
                        force_std: 0.1,
                        measurement_noise_std: 1e-4 * (1.0 + seed as f64),
                    }
                    .prepare(6, locations, 2, noise)
                    .unwrap()
                    .close(a.as_ref(), bp.as_ref(), lqr.k.as_ref(), &place, &options)
                    .unwrap()
                });
                let split = Validation {
                    model: full.clone(),
                    initial_state: x0_big.clone(),
                    sensors: lqg.then(|| Sensors::Fixed(sensors(big, big))),
                    rank: true,
                }
                .prepare(6, locations, 5, &SumAbsDisplacement, dt)
                .unwrap();
                assert!(split.modes.is_some(), "modal damping: block diagonal");
                let mut dense = split.clone();
                dense.modes = None;
                let run = |p: &Prepared| {
                    p.validate(
                        &SumAbsDisplacement,
                        lqr.k.as_ref(),
                        &place,
                        filter.as_ref(),
                        samples,
                    )
                    .unwrap()
                };
                let (got, want) = (run(&split), run(&dense));
                let case = format!("seed {seed}, lqg {lqg}: {got:?} vs {want:?}");
                assert_eq!(got.stable, want.stable, "{case}");
                let rel = |g: f64, w: f64| (g - w).abs() <= 1e-11 * w.abs();
                assert!(rel(got.spectral_radius, want.spectral_radius), "{case}");
                match (got.cost, want.cost, got.residual_share, want.residual_share) {
                    (Some(g), Some(w), Some(gs), Some(ws)) => {
                        assert!(rel(g, w) && (gs - ws).abs() <= 1e-12, "{case}");
                        assert!(ws > 0.0, "{case}: the added modes respond");
                    }
                    (None, None, None, None) => unstable += 1,
                    _ => panic!("{case}"),
                }
            }
        }
        eprintln!("{unstable} unstable validation loops");
    }
}
