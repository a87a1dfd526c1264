//! The README's library block runs as written: its lines stand between the
//! markers below (indented one level), and the README must show exactly them.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use quell::linalg::Mat;
use quell::plant::Chain;

/// The paper's plant as a user's own (A, B, C): B's columns are elements 1, 2, 3.
fn my_model() -> (Mat<f64>, Mat<f64>, Mat<f64>) {
    let ss = Chain::paper()
        .build()
        .unwrap()
        .state_space(&[1, 2, 3])
        .unwrap();
    (ss.a, ss.b, ss.c)
}

#[test]
#[rustfmt::skip] // the block is the README's, as a reader sees it
fn the_library_block_gives_the_papers_numbers() -> Result<(), Box<dyn std::error::Error>> {
    // README:begin
    use quell::{criterion::SumAbsDisplacement, design::{DesignSpec, Designer}, linalg::{Mat, StateSpace}};

    let (a, b, c) = my_model();                            // A 4×4, B 4×3, C 2×4 (faer `Mat`s)
    let spec = DesignSpec::builder().dt(1e-3)              // ZOH at 1 ms
        .weights(Mat::identity(4, 4).as_ref(), Mat::from_fn(1, 1, |_, _| 0.01).as_ref())
        .criterion(Box::new(SumAbsDisplacement))           // J = Σₖ Σᵢ |yᵢ(k)|
        .initial_state(&[1e-3, 0.0, 0.0, 0.0]).horizon(10.0).build()?; // errors name the field
    let designer = Designer::from_state_space(&StateSpace::new(a, b, c)?, spec)?; // one ZOH
    let d = designer.design(&[3])?;                        // the actuator of column 3 of B
    // d.lqr.k (u = −Kx), d.lqr.p, d.lqr.closed_loop = A − BK, d.cost = J, d.discrete = (A, B, C, dt)
    // README:end
    let k: Vec<String> = (0..4).map(|j| format!("{:.4}", d.lqr.k[(0, j)])).collect();
    assert_eq!(k, ["12.3341", "-3.4247", "-1.1017", "-11.5433"]);
    assert_eq!(format!("{:.4}", d.cost), "1.7075");
    assert_eq!((d.discrete.dt, d.discrete.c.nrows()), (1e-3, 2));
    Ok(())
}

#[test]
fn the_readme_shows_the_block_that_runs() {
    let source = include_str!("readme.rs");
    let begin = source.find("// README:begin\n").unwrap() + "// README:begin\n".len();
    let end = source.find("    // README:end").unwrap();
    let block: String = source[begin..end]
        .lines()
        .map(|l| l.strip_prefix("    ").unwrap_or(l))
        .map(|l| format!("{l}\n"))
        .collect();
    let readme = include_str!("../README.md");
    assert!(
        readme.contains(&format!("```rust\n{block}```\n")),
        "README.md's library block differs from tests/readme.rs:\n{block}"
    );
}
