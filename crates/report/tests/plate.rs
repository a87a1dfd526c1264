//! The plate drawn from above (issue 20): every patch site at its element,
//! row by row from (x0, y0), with the J of its placement; the best outlined;
//! and mirror-symmetric sites of a plate symmetric about y = b/2 equally
//! coloured, as their J are equal (tests/reference_plates.rs). And a
//! plate's 208 outputs cut to 64 in the CSVs while J sums all of them.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use quell_report::{figures, simulate, SHOWN_PLACEMENTS};
use quell_study::Study;

/// A cantilever plate (clamped at x = 0) of 4 × 3 elements, one patch on
/// any of its 12 sites, from its first mode.
fn plate() -> Study {
    let config = serde_json::json!({
        "plant": {"plate": {
            "length_x": 0.4, "length_y": 0.3, "thickness": 0.002,
            "youngs_modulus": 70e9, "poisson_ratio": 0.33, "density": 2700,
            "edges": {"x0": "clamped", "x1": "free", "y0": "free", "y1": "free"},
            "elements": [4, 3], "modes": 4, "damping_ratio": 0.01,
            "patch": {"youngs_modulus": 63e9, "poisson_ratio": 0.3, "d31": -1.71e-10, "thickness": 0.0005}
        }},
        "actuators": {"candidates": "all", "count": 1},
        "control": {"dt": 2e-4, "q": "energy", "r": 1e-8},
        "simulation": {"horizon": 0.05, "initial_state": {"mode": 1, "peak_displacement": 1e-3}},
        "criterion": "sum_abs_displacement",
        "search": {"strategy": "exhaustive"}
    });
    Study::from_json(&config.to_string()).unwrap()
}

/// The plate study's results and one of its report figures' SVG.
fn plate_figure(file: &str) -> (quell_study::results::StudyResults, String) {
    let study = plate();
    let results = study.run(None).unwrap();
    let sim = simulate(&study, &results, SHOWN_PLACEMENTS).unwrap();
    let figs = figures::all(&sim, &results).unwrap();
    let svg = figs.into_iter().find(|f| f.file == file).unwrap().svg;
    (results, svg)
}

/// The value of attribute `name` in an SVG element's line.
fn attr<'a>(line: &'a str, name: &str) -> &'a str {
    let start = line.find(&format!(" {name}=\"")).unwrap() + name.len() + 3;
    &line[start..start + line[start..].find('"').unwrap()]
}

#[test]
fn the_plate_drawing_puts_each_site_at_its_element_with_its_j() {
    let (results, svg) = plate_figure("figures/structure.svg");
    let svg = &svg;
    // J of each single-patch placement, by its location.
    let costs: std::collections::HashMap<usize, f64> = results
        .evaluated
        .iter()
        .map(|e| (e.locations[0], e.cost.unwrap()))
        .collect();
    let cost = |loc: usize| costs[&loc];
    let sites: Vec<&str> = svg
        .lines()
        .filter(|l| l.contains("class=\"site\""))
        .collect();
    assert_eq!(sites.len(), 12);
    let at = |loc: usize| {
        let line = sites
            .iter()
            .find(|l| attr(l, "data-location") == loc.to_string())
            .unwrap();
        let num = |n: &str| attr(line, n).parse::<f64>().unwrap();
        (num("x"), num("y"), attr(line, "fill").to_string(), *line)
    };
    for loc in 1..=12 {
        // Location j·4 + i + 1 is element (i, j): x grows with i, y (up) with j.
        let (i, j) = ((loc - 1) % 4, (loc - 1) / 4);
        let (x, y, fill, line) = at(loc);
        assert!(
            line.contains(&format!(
                "element ({i}, {j}): J = {}",
                quell_study::results::sig3(cost(loc))
            )),
            "{line}"
        );
        if i > 0 {
            assert!(x > at(loc - 1).0, "{loc} right of {}", loc - 1);
        }
        if j > 0 {
            assert!(y < at(loc - 4).1, "{loc} above {}", loc - 4);
        }
        // The plate and its first mode are symmetric about y = b/2: row 0
        // mirrors row 2, with the same J (to 1e-9), so the same colour.
        if j == 0 {
            let mirror = loc + 8;
            let rel = (cost(loc) - cost(mirror)).abs() / cost(loc);
            assert!(rel < 1e-9, "{loc} vs {mirror}: {rel:e}");
            assert_eq!(fill, at(mirror).2, "{loc} vs {mirror}");
        }
    }
    // The best (least J) outlined at its element, and only it.
    let best = (1..=12)
        .min_by(|&a, &b| cost(a).total_cmp(&cost(b)))
        .unwrap();
    assert_eq!(results.best.as_ref().unwrap().locations, [best]);
    let outlines: Vec<&str> = svg
        .lines()
        .filter(|l| l.contains("class=\"best\""))
        .collect();
    assert_eq!(outlines.len(), 1);
    let (x, y, _, _) = at(best);
    let ox: f64 = attr(outlines[0], "x").parse().unwrap();
    let oy: f64 = attr(outlines[0], "y").parse().unwrap();
    assert!(
        (ox + 1.0 - x).abs() < 0.01 && (oy + 1.0 - y).abs() < 0.01,
        "{}",
        outlines[0]
    );
    // Sites of different J get different colours: the best's is its own.
    let worst = (1..=12)
        .max_by(|&a, &b| cost(a).total_cmp(&cost(b)))
        .unwrap();
    assert_ne!(at(best).2, at(worst).2);
}

/// The 16 × 12 cantilever plate of docs/examples (208 displacement
/// outputs): the CSVs' 64 outputs are those of largest open-loop peak
/// max |w|, and J is Σₖ Σᵢ |wᵢ(k)| over all 208, both recomputed here from
/// the transients (C x(k) summed naively, not by the criteria's pass).
#[test]
fn many_outputs_write_the_64_largest_and_j_sums_all_208() {
    let mut config: serde_json::Value = serde_json::from_str(include_str!(
        "../../../docs/examples/cantilever-plate-greedy.json"
    ))
    .unwrap();
    config["actuators"] = serde_json::json!({"candidates": [1, 6, 97], "count": 1});
    config["search"] = serde_json::json!({"strategy": "exhaustive"});
    let study = Study::from_json(&config.to_string()).unwrap();
    let results = study.run(None).unwrap();
    let sim = simulate(&study, &results, SHOWN_PLACEMENTS).unwrap();
    let c = &sim.displacement;
    assert_eq!(c.nrows(), 208);
    let w = |x: &faer::Mat<f64>, i: usize, k: usize| -> f64 {
        (0..c.ncols()).map(|j| c[(i, j)] * x[(k, j)]).sum()
    };
    let open = &sim.responses[0].uncontrolled.states;
    let peak: Vec<f64> = (0..208)
        .map(|i| (0..sim.samples).fold(0.0_f64, |m, k| m.max(w(open, i, k).abs())))
        .collect();
    // 64 written, none with a smaller peak than one left out (mirror nodes
    // of this symmetric plate tie to rounding, so either of a pair may go).
    let top = sim.written_outputs.clone();
    assert_eq!(top.len(), 64);
    let least_written = top.iter().map(|&i| peak[i]).fold(f64::INFINITY, f64::min);
    let most_left = (0..208)
        .filter(|i| !top.contains(i))
        .map(|i| peak[i])
        .fold(0.0, f64::max);
    assert!(
        least_written >= most_left * (1.0 - 1e-9),
        "{least_written} < {most_left}"
    );
    assert!(top.windows(2).all(|p| p[0] < p[1]), "output order");
    assert_eq!(sim.columns.outputs, top);
    assert_eq!(sim.columns.coordinates, (0..10).collect::<Vec<_>>());
    for r in &sim.responses {
        let x = &r.controlled.states;
        let sum = |outputs: &mut dyn Iterator<Item = usize>| -> f64 {
            outputs
                .map(|i| (0..sim.samples).map(|k| w(x, i, k).abs()).sum::<f64>())
                .sum()
        };
        let all = sum(&mut (0..208));
        assert!(
            (all - r.cost).abs() <= 1e-9 * r.cost,
            "{}: {all} vs J {}",
            r.label,
            r.cost
        );
        let written = sum(&mut top.iter().copied());
        assert!(
            written < (1.0 - 1e-3) * r.cost,
            "{}: the 64 alone {written}",
            r.label
        );
    }
}

/// The mode colour maps show the mode shapes: each element's cell carries
/// the mean of its corners' w (peak +1) and is coloured by the key (blue
/// −1, white 0, red +1, recomputed here). On the cantilever plate,
/// symmetric about y = b/2, mode 1 (first bending) is symmetric and grows
/// from the clamped edge to the free end in every row, with its peak in the
/// free end's row of cells; mode 2 (torsion) is antisymmetric, white along
/// the middle row.
#[test]
fn the_mode_colour_maps_show_bending_then_torsion() {
    let (_, svg) = plate_figure("figures/modes.svg");
    // The key as the caption states it: white blended toward red #b2182b
    // for w > 0, toward blue #2166ac for w < 0, by |w|.
    let key = |t: f64| -> String {
        let end: [u8; 3] = if t < 0.0 {
            [0x21, 0x66, 0xac]
        } else {
            [0xb2, 0x18, 0x2b]
        };
        end.iter()
            .map(|&c| {
                format!(
                    "{:02x}",
                    (255.0 - (255.0 - f64::from(c)) * t.abs()).round() as u8
                )
            })
            .fold("#".to_string(), |acc, c| acc + &c)
    };
    // w[mode][j][i] from the cells.
    let mut w = vec![vec![vec![f64::NAN; 4]; 3]; 4];
    let mut cells = 0;
    for line in svg.lines().filter(|l| l.contains("class=\"cell\"")) {
        let mode: usize = attr(line, "data-mode").parse().unwrap();
        let (i, j) = attr(line, "data-element").split_once(',').unwrap();
        let (i, j): (usize, usize) = (i.parse().unwrap(), j.parse().unwrap());
        let value: f64 = attr(line, "data-w").parse().unwrap();
        assert_eq!(attr(line, "fill"), key(value), "{line}");
        w[mode - 1][j][i] = value;
        cells += 1;
    }
    assert_eq!(cells, 4 * 12, "4 modes × 12 elements");
    let m1 = &w[0];
    for j in 0..3 {
        for i in 1..4 {
            assert!(m1[j][i] > m1[j][i - 1], "mode 1 row {j}: {:?}", m1[j]);
        }
        assert!((m1[j][0] - m1[2 - j][0]).abs() < 1e-6, "mode 1 symmetric");
    }
    let peak = m1.iter().flatten().fold(0.0_f64, |a, &b| a.max(b.abs()));
    assert!(m1.iter().all(|row| row[3] > 0.9 * peak), "{m1:?}");
    let m2 = &w[1];
    for i in 0..4 {
        assert!(
            (m2[0][i] + m2[2][i]).abs() < 1e-6,
            "mode 2 antisymmetric: {m2:?}"
        );
        assert!(m2[1][i].abs() < 1e-6, "mode 2 middle row white: {m2:?}");
    }
    assert!(
        m2[0][3].abs() > 0.5,
        "torsion largest at the free end: {m2:?}"
    );
}
