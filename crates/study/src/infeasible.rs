//! An infeasible placement's reason, in the model's own terms.
//!
//! The design layer words its errors in states (it sees a state space); a
//! study knows the model behind it. An unstabilisable placement (the Hautus
//! test of [`quell_lqr::pbh`]) then also names the modes those states belong
//! to — x = [η; η̇] for a modal model, so state s is mode (s mod r) + 1 — and
//! says which are rigid-body modes (kept at 0 Hz by `rigid_body_modes:
//! include`), which is why no actuator could move them.

use quell_design::DesignError;
use quell_lqr::pbh::Unreachable;
use quell_lqr::LqrError;

use crate::model::Model;

/// The reason `evaluated[].error` gives for a placement the design refused.
pub(crate) fn reason(model: &Model, e: &DesignError) -> String {
    let text = e.to_string();
    let unreachable = match e {
        DesignError::Lqr(LqrError::NotStabilisable(u)) => Some(u),
        DesignError::Lqr(LqrError::Filter(inner)) => match inner.as_ref() {
            LqrError::NotStabilisable(u) => Some(u),
            _ => None,
        },
        _ => None,
    };
    match unreachable {
        Some(u) if model.modal => format!("{text}; {}", modes(model, u)),
        _ => text,
    }
}

/// "that is mode 1 (0 Hz, a rigid-body mode) of the modal state [η; η̇]".
fn modes(model: &Model, u: &Unreachable) -> String {
    let r = model.natural_frequencies_hz.len();
    let mut modes: Vec<usize> = u.states.iter().map(|s| s % r.max(1)).collect();
    modes.sort_unstable();
    modes.dedup();
    let named: Vec<String> = modes
        .iter()
        .map(|&i| {
            let f = model
                .natural_frequencies_hz
                .get(i)
                .copied()
                .unwrap_or(f64::NAN);
            if f == 0.0 {
                format!("mode {} (0 Hz, a rigid-body mode)", i + 1)
            } else {
                format!("mode {} ({f:.6} Hz)", i + 1)
            }
        })
        .collect();
    let rigid = modes
        .iter()
        .all(|&i| model.natural_frequencies_hz.get(i) == Some(&0.0));
    let why = if rigid {
        ": the chosen actuators do no work on this rigid-body motion; exclude the rigid-body \
         modes (`rigid_body_modes: \"exclude\"`) or choose actuators that move it"
    } else {
        ""
    };
    format!(
        "in the modal state [η; η̇] of {r} modes that is {}{why}",
        named.join(", ")
    )
}
