//! Colour scales, "nice" ticks and the labels the structure figures share.

use plotters::prelude::*;
use quell_study::results::sig3;

/// Below this ratio of the largest to the smallest positive |φᵢᵀ f_ℓ| the
/// heat map's colours are linear in the value, above it logarithmic (over
/// [`LOG_DECADES`] decades), so that a mode whose inputs are all much
/// smaller than another's still shows which locations reach it.
const LOG_ABOVE: f64 = 30.0;

/// Decades a logarithmic colour scale spans below its maximum.
pub(super) const LOG_DECADES: f64 = 3.0;

/// Viridis (matplotlib's perceptually uniform map) at t ∈ [0, 1]: dark
/// purple at 0, yellow at 1; linear between nine of its colours.
pub fn viridis(t: f64) -> RGBColor {
    const STOPS: [(u8, u8, u8); 9] = [
        (68, 1, 84),
        (72, 40, 120),
        (62, 73, 137),
        (49, 104, 142),
        (38, 130, 142),
        (31, 158, 137),
        (53, 183, 121),
        (110, 206, 88),
        (253, 231, 37),
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let x = t * (STOPS.len() - 1) as f64;
    let k = (x.floor() as usize).min(STOPS.len() - 2);
    let f = x - k as f64;
    let mix = |a: u8, b: u8| (f64::from(a) + f * (f64::from(b) - f64::from(a))).round() as u8;
    let (a, b) = (STOPS[k], STOPS[k + 1]);
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// "Nice" ticks (steps of 1, 2 or 5 × 10ᵏ) in [lo, hi], about `target` of
/// them, and the step.
pub(super) fn nice_ticks(lo: f64, hi: f64, target: usize) -> (Vec<f64>, f64) {
    let span = hi - lo;
    if !(span > 0.0 && span.is_finite()) {
        return (vec![lo], 1.0);
    }
    let raw = span / target.max(1) as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw * (1.0 - 1e-9))
        .unwrap_or(10.0 * mag);
    let first = (lo / step - 1e-9).ceil() as i64;
    let last = (hi / step + 1e-9).floor() as i64;
    ((first..=last).map(|k| k as f64 * step).collect(), step)
}

/// A tick label with the decimals a step needs ("0.1", "0.25", "20").
pub(super) fn tick_label(v: f64, step: f64) -> String {
    let decimals = (-step.log10() - 1e-9).ceil().clamp(0.0, 12.0) as usize;
    let text = format!("{v:.decimals$}");
    match text.strip_prefix('-') {
        Some(rest) if rest.chars().all(|c| c == '0' || c == '.') => rest.to_string(),
        _ => text,
    }
}

/// "6.58 Hz" (three significant digits).
pub(super) fn hz(f: f64) -> String {
    format!("{} Hz", sig3(f))
}

/// A colour scale from values to t ∈ [0, 1] (then [`viridis`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Scale {
    pub(super) lo: f64,
    pub(super) hi: f64,
    pub(super) log: bool,
}

impl Scale {
    /// Linear from the least to the largest finite value.
    pub(super) fn linear(values: impl Iterator<Item = f64>) -> Option<Self> {
        let (lo, hi) =
            values
                .filter(|v| v.is_finite())
                .fold(None, |acc: Option<(f64, f64)>, v| {
                    Some(acc.map_or((v, v), |(lo, hi)| (lo.min(v), hi.max(v))))
                })?;
        Some(Self { lo, hi, log: false })
    }

    /// For magnitudes ≥ 0: linear from 0 to the largest, or logarithmic
    /// over [`LOG_DECADES`] decades below it when the positive values span
    /// more than [`LOG_ABOVE`].
    pub(super) fn magnitudes(values: &[f64]) -> Option<Self> {
        let hi = values
            .iter()
            .copied()
            .filter(|v| v.is_finite())
            .fold(0.0, f64::max);
        if hi <= 0.0 {
            return None;
        }
        let least = values
            .iter()
            .copied()
            .filter(|v| v.is_finite() && *v > 0.0)
            .fold(hi, f64::min);
        if hi / least > LOG_ABOVE {
            Some(Self {
                lo: hi * 10f64.powf(-LOG_DECADES),
                hi,
                log: true,
            })
        } else {
            Some(Self {
                lo: 0.0,
                hi,
                log: false,
            })
        }
    }

    /// t of a value, clamped to [0, 1]; 0.5 when the scale is one value.
    pub(super) fn t(&self, v: f64) -> f64 {
        if self.hi <= self.lo {
            return 0.5;
        }
        let t = if self.log {
            (v.max(self.lo) / self.lo).log10() / (self.hi / self.lo).log10()
        } else {
            (v - self.lo) / (self.hi - self.lo)
        };
        t.clamp(0.0, 1.0)
    }

    /// Ticks of a colour bar: (t, label).
    pub(super) fn ticks(&self) -> Vec<(f64, String)> {
        if self.hi <= self.lo {
            return vec![(0.5, sig3(self.hi))];
        }
        if self.log {
            let first = self.lo.log10().ceil() as i32;
            let last = self.hi.log10().floor() as i32;
            return (first..=last)
                .map(|e| {
                    let v = 10f64.powi(e);
                    (self.t(v), format!("1e{e}"))
                })
                .collect();
        }
        let (ticks, _) = nice_ticks(self.lo, self.hi, 5);
        ticks.into_iter().map(|v| (self.t(v), sig3(v))).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn viridis_ends_and_middle() {
        assert_eq!(viridis(0.0), RGBColor(68, 1, 84));
        assert_eq!(viridis(1.0), RGBColor(253, 231, 37));
        assert_eq!(viridis(0.5), RGBColor(38, 130, 142));
        assert_eq!(viridis(f64::NAN), RGBColor(68, 1, 84));
    }

    #[test]
    fn ticks_are_nice() {
        let (t, step) = nice_ticks(0.0, 0.5, 8);
        assert_eq!(step, 0.1);
        assert_eq!(t.len(), 6);
        let (t, step) = nice_ticks(0.0, 0.5, 10);
        assert_eq!((t.len(), step), (11, 0.05));
        assert_eq!(tick_label(0.1, 0.1), "0.1");
        assert_eq!(tick_label(0.25, 0.05), "0.25");
        assert_eq!(tick_label(-0.5, 0.5), "-0.5");
        assert_eq!(tick_label(40.0, 20.0), "40");
        let (t, _) = nice_ticks(11.1, 78.4, 5);
        assert_eq!(t, vec![20.0, 40.0, 60.0]);
    }

    #[test]
    fn log_scale_when_magnitudes_spread() {
        let s = Scale::magnitudes(&[0.0, 1.0, 85.0]).unwrap();
        assert!(s.log);
        assert!((s.t(85.0) - 1.0).abs() < 1e-12 && s.t(0.0) == 0.0);
        assert!(
            (s.t(8.5) - 2.0 / 3.0).abs() < 1e-12,
            "8.5 is two of the three decades 0.085 … 85 up"
        );
        let s = Scale::magnitudes(&[0.0, 1.0, 3.0]).unwrap();
        assert!(!s.log);
        assert_eq!(s.t(1.5), 0.5);
    }
}
