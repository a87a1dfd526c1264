//! A 6 240-DOF 3-D solid FE model, as a user exports one: a steel
//! cantilever block of 8-node hexahedra (trilinear, 2×2×2 Gauss points,
//! lumped mass), 27 × 10 × 8 nodes, the face x = 0 clamped, so 2 080 free
//! nodes × 3 translations. Its default study (every DOF a displacement
//! output) must write at most 20 MB: the trajectory CSVs carry the modal
//! coordinates and 64 of the 6 240 outputs.
//!
//! `QUELL_SOLID_DIR=DIR cargo test -p quell-cli --test solid` leaves the
//! model and its config in DIR (docs/performance.md times the release
//! binary on it).

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

use common::{quell_in, read_json};
use serde_json::json;

/// Nodes along x, y, z; element size (m).
const NODES: [usize; 3] = [27, 10, 8];
const H: f64 = 0.02;

/// The 24×24 stiffness of a cube of side `H` (E, ν) and its nodes' offsets,
/// nodes ordered by (i, j, k) ∈ {0, 1}³ with i fastest.
fn hex8(e: f64, nu: f64) -> [[f64; 24]; 24] {
    let lam = e * nu / ((1.0 + nu) * (1.0 - 2.0 * nu));
    let mu = e / (2.0 * (1.0 + nu));
    let mut d = [[0.0; 6]; 6];
    for (i, row) in d.iter_mut().enumerate().take(3) {
        for (j, v) in row.iter_mut().enumerate().take(3) {
            *v = lam + if i == j { 2.0 * mu } else { 0.0 };
        }
    }
    for (i, row) in d.iter_mut().enumerate().skip(3) {
        row[i] = mu;
    }
    let g = 1.0 / 3f64.sqrt();
    let mut k = [[0.0; 24]; 24];
    let corner = |a: usize| {
        [
            if a & 1 == 0 { -1.0 } else { 1.0 },
            if a & 2 == 0 { -1.0 } else { 1.0 },
            if a & 4 == 0 { -1.0 } else { 1.0 },
        ]
    };
    for p in 0..8 {
        let xi = corner(p).map(|c| c * g);
        // dN_a/dx = (2/H) dN_a/dξ.
        let mut dn = [[0.0; 3]; 8];
        for (a, dna) in dn.iter_mut().enumerate() {
            let c = corner(a);
            let f = |t: usize| 1.0 + c[t] * xi[t];
            dna[0] = c[0] * f(1) * f(2) / 8.0 * 2.0 / H;
            dna[1] = c[1] * f(0) * f(2) / 8.0 * 2.0 / H;
            dna[2] = c[2] * f(0) * f(1) / 8.0 * 2.0 / H;
        }
        let mut b = [[0.0; 24]; 6];
        for (a, n) in dn.iter().enumerate() {
            let c = 3 * a;
            b[0][c] = n[0];
            b[1][c + 1] = n[1];
            b[2][c + 2] = n[2];
            b[3][c] = n[1];
            b[3][c + 1] = n[0];
            b[4][c + 1] = n[2];
            b[4][c + 2] = n[1];
            b[5][c] = n[2];
            b[5][c + 2] = n[0];
        }
        let det = H * H * H / 8.0;
        for i in 0..24 {
            for j in 0..24 {
                let mut s = 0.0;
                for r in 0..6 {
                    for q in 0..6 {
                        s += b[r][i] * d[r][q] * b[q][j];
                    }
                }
                k[i][j] += s * det;
            }
        }
    }
    k
}

/// Writes M.mtx, K.mtx, F.mtx (4 locations: z forces at the tip's corners)
/// and config.json for the block into `dir`; returns the free DOFs.
fn write_block(dir: &Path) -> usize {
    let [nx, ny, nz] = NODES;
    let node = |i: usize, j: usize, k: usize| i + nx * (j + ny * k);
    // Free DOF numbers (0-based) of each node; nodes at x = 0 are clamped.
    let mut dof = vec![None; nx * ny * nz];
    let mut n = 0;
    for k in 0..nz {
        for j in 0..ny {
            for i in 1..nx {
                dof[node(i, j, k)] = Some(n);
                n += 3;
            }
        }
    }
    let ke = hex8(210e9, 0.3);
    let mut k_lower: BTreeMap<(usize, usize), f64> = BTreeMap::new();
    let mut mass = vec![0.0; n];
    let lumped = 7850.0 * H * H * H / 8.0;
    for ek in 0..nz - 1 {
        for ej in 0..ny - 1 {
            for ei in 0..nx - 1 {
                let nodes: Vec<usize> = (0..8)
                    .map(|a| node(ei + (a & 1), ej + (a >> 1 & 1), ek + (a >> 2 & 1)))
                    .collect();
                for (a, &na) in nodes.iter().enumerate() {
                    let Some(da) = dof[na] else { continue };
                    for c in 0..3 {
                        mass[da + c] += lumped;
                    }
                    for (b, &nb) in nodes.iter().enumerate() {
                        let Some(db) = dof[nb] else { continue };
                        for r in 0..3 {
                            for c in 0..3 {
                                let (gi, gj) = (da + r, db + c);
                                if gi >= gj {
                                    *k_lower.entry((gi, gj)).or_default() +=
                                        ke[3 * a + r][3 * b + c];
                                }
                            }
                        }
                    }
                }
            }
        }
    }
    let mut k_text = format!(
        "%%MatrixMarket matrix coordinate real symmetric\n{n} {n} {}\n",
        k_lower.len()
    );
    for ((i, j), v) in &k_lower {
        writeln!(k_text, "{} {} {v:e}", i + 1, j + 1).unwrap();
    }
    let mut m_text = format!("%%MatrixMarket matrix coordinate real symmetric\n{n} {n} {n}\n");
    for (i, v) in mass.iter().enumerate() {
        writeln!(m_text, "{} {} {v:e}", i + 1, i + 1).unwrap();
    }
    let tip = [(0, 0), (ny - 1, 0), (0, nz - 1), (ny - 1, nz - 1)];
    let mut f_text = format!("%%MatrixMarket matrix coordinate real general\n{n} 4 4\n");
    for (l, &(j, k)) in tip.iter().enumerate() {
        let d = dof[node(nx - 1, j, k)].unwrap() + 2;
        writeln!(f_text, "{} {} 1", d + 1, l + 1).unwrap();
    }
    std::fs::write(dir.join("K.mtx"), k_text).unwrap();
    std::fs::write(dir.join("M.mtx"), m_text).unwrap();
    std::fs::write(dir.join("F.mtx"), f_text).unwrap();
    let config = json!({
        "plant": {"fe_model": {
            "mass": "M.mtx", "stiffness": "K.mtx", "influence": "F.mtx",
            "damping_ratio": 0.01, "modes": 10
        }},
        "actuators": {"candidates": "all", "count": 1},
        "control": {"dt": 1e-4, "q": "energy", "r": 1e-6},
        "simulation": {"horizon": 0.05, "initial_state": {"mode": 1, "peak_displacement": 1e-4}},
        "criterion": "sum_abs_displacement",
        "search": {"strategy": "exhaustive"}
    });
    std::fs::write(
        dir.join("config.json"),
        serde_json::to_string_pretty(&config).unwrap(),
    )
    .unwrap();
    n
}

fn bytes(dir: &Path) -> u64 {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let e = e.unwrap();
            if e.file_type().unwrap().is_dir() {
                bytes(&e.path())
            } else {
                e.metadata().unwrap().len()
            }
        })
        .sum()
}

#[test]
fn a_6240_dof_solid_writes_at_most_20_mb_by_default() {
    let root = tempfile::tempdir().unwrap();
    let dir = match std::env::var_os("QUELL_SOLID_DIR") {
        Some(d) => std::path::PathBuf::from(d),
        None => root.path().to_path_buf(),
    };
    std::fs::create_dir_all(&dir).unwrap();
    assert_eq!(write_block(&dir), 6240);
    let output = quell_in(&dir, &["study", "--config", "config.json", "--out", "out"]);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "{stderr}");
    assert!(
        stderr.contains("carry 64 of the 6240 displacement outputs"),
        "{stderr}"
    );
    let out = dir.join("out");
    let results = read_json(&out.join("results.json"));
    assert_eq!(results["model"]["dofs"], 6240);
    assert_eq!(results["model"]["written_outputs"]["of"], 6240);
    let written = bytes(&out);
    assert!(written <= 20_000_000, "{written} bytes written");
    // The model is the block: its first bending mode (about the thinner
    // side, h = 0.14 m) near the Euler–Bernoulli value 1.875²/(2π L²)·√(E h²/(12ρ))
    // = 432 Hz, which a stubby block (L/h = 3.7: shear, rotary inertia) lowers
    // and fully integrated trilinear hexahedra (shear locking) raise.
    let f1 = results["model"]["natural_frequencies_hz"][0]
        .as_f64()
        .unwrap();
    let beam = 1.875f64.powi(2) / (2.0 * std::f64::consts::PI * 0.52 * 0.52)
        * (210e9_f64 * 0.14 * 0.14 / (12.0 * 7850.0)).sqrt();
    assert!(
        (0.7 * beam..1.5 * beam).contains(&f1),
        "f1 = {f1}, beam {beam}"
    );
}
