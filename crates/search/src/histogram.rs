//! A histogram of costs on fixed logarithmic bins, so that histograms of
//! separate runs (shards) add up exactly to the one-run histogram.
//!
//! Bin edges do not depend on the data: bin e of sign s holds the costs c with
//! s·c ∈ [10^(e/10), 10^((e+1)/10)), ten bins per decade (each 26 % wide);
//! zero has its own bin. A value lands in the same bin whichever process
//! counts it, so merging is adding counts.

use std::collections::BTreeMap;

/// Bins per decade of |cost|.
pub const BINS_PER_DECADE: i32 = 10;

/// Counts of costs per logarithmic bin.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Histogram {
    /// (sign, exponent) → count; sign is −1, 0 (the value 0) or +1.
    counts: BTreeMap<(i8, i32), u64>,
}

/// One non-empty bin: the costs in [`lower`, `upper`) (for negative costs,
/// (`lower`, `upper`]; the zero bin has `lower` = `upper` = 0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bin {
    /// The lower edge.
    pub lower: f64,
    /// The upper edge.
    pub upper: f64,
    /// Costs in the bin.
    pub count: u64,
}

fn edge(exponent: i32) -> f64 {
    10f64.powf(f64::from(exponent) / f64::from(BINS_PER_DECADE))
}

/// The bin of a finite |x| > 0, with the rounding of log10 at an edge
/// corrected so that the bin's edges bracket x as computed by [`edge`].
fn exponent(magnitude: f64) -> i32 {
    let mut e = (f64::from(BINS_PER_DECADE) * magnitude.log10()).floor() as i32;
    if magnitude < edge(e) {
        e -= 1;
    } else if magnitude >= edge(e + 1) {
        e += 1;
    }
    e
}

impl Histogram {
    /// An empty histogram.
    pub fn new() -> Self {
        Self::default()
    }

    /// The bin of a finite value; `None` for a non-finite one (it is no cost).
    fn key(x: f64) -> Option<(i8, i32)> {
        if !x.is_finite() {
            None
        } else if x == 0.0 {
            Some((0, 0))
        } else {
            Some((if x > 0.0 { 1 } else { -1 }, exponent(x.abs())))
        }
    }

    /// Counts a finite value; a non-finite one is ignored (it is no cost).
    pub fn add(&mut self, x: f64) {
        if let Some(key) = Self::key(x) {
            *self.counts.entry(key).or_default() += 1;
        }
    }

    /// Takes back one count of `x` (e.g. a placement that two merged runs
    /// both counted); `false`, and nothing changes, if `x`'s bin is empty.
    pub fn remove(&mut self, x: f64) -> bool {
        let Some(key) = Self::key(x) else {
            return false;
        };
        match self.counts.get_mut(&key) {
            None => false,
            Some(c) => {
                *c -= 1;
                if *c == 0 {
                    self.counts.remove(&key);
                }
                true
            }
        }
    }

    /// Adds another histogram's counts (bins are the same for every histogram).
    pub fn merge(&mut self, other: &Histogram) {
        for (k, c) in &other.counts {
            *self.counts.entry(*k).or_default() += c;
        }
    }

    /// The histogram of the negated values (each bin mirrored), e.g. J from
    /// the −J a search minimised.
    pub fn negated(&self) -> Histogram {
        Histogram {
            counts: self
                .counts
                .iter()
                .map(|(&(s, e), &c)| ((-s, e), c))
                .collect(),
        }
    }

    /// Values counted.
    pub fn total(&self) -> u64 {
        self.counts.values().sum()
    }

    /// The non-empty bins in increasing order of value.
    pub fn bins(&self) -> Vec<Bin> {
        let mut bins: Vec<Bin> = self
            .counts
            .iter()
            .map(|(&(s, e), &count)| {
                let (lo, hi) = (edge(e), edge(e + 1));
                let (lower, upper) = match s {
                    0 => (0.0, 0.0),
                    1 => (lo, hi),
                    _ => (-hi, -lo),
                };
                Bin {
                    lower,
                    upper,
                    count,
                }
            })
            .collect();
        bins.sort_by(|a, b| a.lower.total_cmp(&b.lower));
        bins
    }

    /// Rebuilds a histogram from its bins (as [`Histogram::bins`] gives
    /// them, e.g. read back from a file); `None` if a bin's edges are not
    /// this histogram's edges.
    pub fn from_bins(bins: &[Bin]) -> Option<Histogram> {
        let mut h = Histogram::new();
        for b in bins {
            let key = if b.lower == 0.0 && b.upper == 0.0 {
                (0, 0)
            } else if b.lower > 0.0 {
                (1, exponent(b.lower))
            } else {
                (-1, exponent(-b.upper))
            };
            let mut probe = Histogram::new();
            probe.counts.insert(key, b.count);
            let rebuilt = probe.bins()[0];
            if rebuilt.lower != b.lower || rebuilt.upper != b.upper {
                return None;
            }
            *h.counts.entry(key).or_default() += b.count;
        }
        Some(h)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_value_lies_in_its_bin() {
        let mut x = 1e-12;
        while x < 1e12 {
            for v in [x, -x] {
                let mut h = Histogram::new();
                h.add(v);
                let b = h.bins()[0];
                if v > 0.0 {
                    assert!(b.lower <= v && v < b.upper, "{v} not in {b:?}");
                } else {
                    assert!(b.lower < v && v <= b.upper, "{v} not in {b:?}");
                }
            }
            x *= 1.0173;
        }
        // Exact edges land in the bin they open.
        for e in -40..40 {
            let mut h = Histogram::new();
            h.add(edge(e));
            assert_eq!(h.bins()[0].lower, edge(e));
        }
    }

    #[test]
    fn shards_merge_to_the_one_run_histogram() {
        let values: Vec<f64> = (0..1000)
            .map(|i| (f64::from(i) * 0.37).sin() * 10f64.powi(i % 7 - 3))
            .collect();
        let mut one = Histogram::new();
        values.iter().for_each(|&v| one.add(v));
        let mut merged = Histogram::new();
        for part in values.chunks(137) {
            let mut h = Histogram::new();
            part.iter().for_each(|&v| h.add(v));
            merged.merge(&h);
        }
        assert_eq!(merged, one);
        assert_eq!(one.total(), 1000);
        assert_eq!(Histogram::from_bins(&one.bins()), Some(one.clone()));
        assert_eq!(one.negated().negated(), one);
        let neg = one.negated().bins();
        assert_eq!(neg.len(), one.bins().len());
        assert_eq!(neg[0].upper, -one.bins().last().unwrap().lower);
    }

    #[test]
    fn remove_takes_back_what_add_counted() {
        let mut h = Histogram::new();
        h.add(2.7);
        h.add(2.6);
        h.add(-0.01);
        let before = h.clone();
        h.add(2.65);
        assert!(h.remove(2.65));
        assert_eq!(h, before);
        assert!(h.remove(-0.01));
        assert_eq!(h.bins().len(), 1, "an emptied bin is gone");
        assert!(!h.remove(-0.01), "nothing left in that bin");
        assert!(!h.remove(f64::NAN));
        assert_eq!(h.total(), 2);
    }

    #[test]
    fn foreign_edges_are_refused() {
        let bad = [Bin {
            lower: 1.0,
            upper: 2.0,
            count: 3,
        }];
        assert_eq!(Histogram::from_bins(&bad), None);
    }

    #[test]
    fn zero_and_non_finite() {
        let mut h = Histogram::new();
        h.add(0.0);
        h.add(f64::NAN);
        h.add(f64::INFINITY);
        assert_eq!(h.total(), 1);
        assert_eq!(h.bins()[0].lower, 0.0);
    }
}
