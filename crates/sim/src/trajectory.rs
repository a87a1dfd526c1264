//! The trajectory path: every state and every actuator force.

use faer::{Mat, MatRef};

use crate::{Result, SimError};

/// States and forces at samples k = 0 … N−1.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// N × n: row k is x(k)ᵀ.
    pub states: Mat<f64>,
    /// N × m: row k is u(k)ᵀ = −(K x(k))ᵀ; zero columns for the open loop.
    pub forces: Mat<f64>,
}

/// Simulates x(k+1) = A x(k) + B u(k) with u(k) = −K x(k) and records everything.
///
/// `gain = None` is the open loop (u = 0), which still records m = B's
/// column count of zero forces so that controlled and uncontrolled runs line up.
pub fn trajectory(
    a: MatRef<'_, f64>,
    b: MatRef<'_, f64>,
    gain: Option<MatRef<'_, f64>>,
    x0: &[f64],
    steps: usize,
) -> Result<Trajectory> {
    let n = a.nrows();
    let m = b.ncols();
    let dim = |what, expected: String, got: String| SimError::Dimension {
        what,
        expected,
        got,
    };
    if a.ncols() != n {
        return Err(dim("A", "square".into(), format!("{}×{}", n, a.ncols())));
    }
    if b.nrows() != n {
        return Err(dim("B", format!("{n} rows"), format!("{} rows", b.nrows())));
    }
    if let Some(k) = gain {
        if k.nrows() != m || k.ncols() != n {
            return Err(dim(
                "K",
                format!("{m}×{n}"),
                format!("{}×{}", k.nrows(), k.ncols()),
            ));
        }
    }
    if x0.len() != n {
        return Err(dim(
            "initial state",
            format!("{n} entries"),
            format!("{} entries", x0.len()),
        ));
    }
    if !x0.iter().all(|v| v.is_finite()) {
        return Err(SimError::NonFinite {
            what: "initial state",
        });
    }
    let mut states = Mat::zeros(steps, n);
    let mut forces = Mat::zeros(steps, m);
    let mut x = Mat::from_fn(n, 1, |i, _| x0[i]);
    for k in 0..steps {
        for i in 0..n {
            states[(k, i)] = x[(i, 0)];
        }
        let next = match gain {
            Some(g) => {
                let u = -(g * &x);
                for j in 0..m {
                    forces[(k, j)] = u[(j, 0)];
                }
                a * &x + b * &u
            }
            None => a * &x,
        };
        x = next;
    }
    Ok(Trajectory { states, forces })
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::mat;

    #[test]
    fn trajectory_agrees_with_fold() {
        let a = mat![[0.9, 0.1], [-0.1, 0.9]];
        let b = mat![[0.0], [1.0]];
        let k = mat![[0.2, 0.3]];
        let t = trajectory(a.as_ref(), b.as_ref(), Some(k.as_ref()), &[1.0, 0.0], 100).unwrap();
        let cl = &a - &b * &k;
        let j = crate::fold_naive(cl.as_ref(), &[1.0, 0.0], 100, |x| x[0].abs()).unwrap();
        let s: f64 = (0..100).map(|i| t.states[(i, 0)].abs()).sum();
        assert!((s - j).abs() < 1e-14 * j);
        // u(0) = −K x(0) = −0.2.
        assert!((t.forces[(0, 0)] + 0.2).abs() < 1e-16);
    }
}
