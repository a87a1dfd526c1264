//! The search's progress bar on stderr (`quell study`, `cargo xtask study`).
//!
//! The bar draws to a hidden target at first and moves to stderr only once
//! the search has run for [`DELAY`], so a short study prints nothing extra.
//! indicatif's stderr target stays silent when stderr is not a terminal, and
//! `--quiet` disables the bar altogether.

use std::io::IsTerminal;
use std::sync::mpsc;
use std::thread::JoinHandle;
use std::time::Duration;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use quell_search::{Observer, Progress};
use quell_study::config::SearchConfig;
use quell_study::results::{placement_label, sig3};
use quell_study::Study;

/// How long a search runs before its bar appears.
pub const DELAY: Duration = Duration::from_secs(1);

/// An [`Observer`] that drives a progress bar.
pub struct SearchProgress<'a> {
    study: &'a Study,
    bar: ProgressBar,
    /// GA: count evaluations asked (repeats included); else distinct placements.
    count_asked: bool,
    /// Dropping it tells the reveal thread that the search is over.
    stop: Option<mpsc::Sender<()>>,
    reveal: Option<JoinHandle<()>>,
}

impl<'a> SearchProgress<'a> {
    /// A bar sized for the study's search; `enabled = false` (or stderr not a
    /// terminal) keeps it hidden.
    pub fn new(study: &'a Study, enabled: bool) -> Self {
        let space = study.space().size().and_then(|s| u64::try_from(s).ok());
        let (len, count_asked, unit) = match &study.config().search.strategy {
            SearchConfig::Exhaustive(_) => (space, false, "placements"),
            // Greedy's length is not known in advance: a spinner-like count.
            SearchConfig::Greedy(_) => (None, false, "placements"),
            // Branch and bound evaluates an unknown share of the space.
            SearchConfig::BranchAndBound(_) => (None, true, "evaluations"),
            SearchConfig::Random(p) => (
                Some(space.map_or(p.samples as u64, |s| s.min(p.samples as u64))),
                false,
                "placements",
            ),
            // An upper bound: the initial population, then population − elite
            // children per generation; the GA may stop earlier.
            SearchConfig::Ga(p) => (
                Some(
                    p.generations
                        .saturating_mul(p.population.saturating_sub(p.elite))
                        .saturating_add(p.population) as u64,
                ),
                true,
                "evaluations",
            ),
            // Other strategies (greedy): no known length, count evaluations asked.
            #[allow(unreachable_patterns)]
            _ => (None, true, "evaluations"),
        };
        let bar = ProgressBar::with_draw_target(len, ProgressDrawTarget::hidden());
        let template =
            format!("{{spinner}} {{elapsed}} [{{wide_bar}}] {{pos}}/{{len}} {unit} {{msg}}");
        bar.set_style(
            ProgressStyle::with_template(&template)
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        let (stop, reveal) = if enabled && std::io::stderr().is_terminal() {
            let (tx, rx) = mpsc::channel::<()>();
            let shown = bar.clone();
            let handle = std::thread::spawn(move || {
                if let Err(mpsc::RecvTimeoutError::Timeout) = rx.recv_timeout(DELAY) {
                    shown.set_draw_target(ProgressDrawTarget::stderr());
                    shown.enable_steady_tick(Duration::from_millis(120));
                }
            });
            (Some(tx), Some(handle))
        } else {
            (None, None)
        };
        Self {
            study,
            bar,
            count_asked,
            stop,
            reveal,
        }
    }

    /// Ends the bar and erases it.
    pub fn finish(mut self) {
        drop(self.stop.take());
        if let Some(handle) = self.reveal.take() {
            // The thread only sleeps and flips the draw target; it cannot panic.
            let _ = handle.join();
        }
        self.bar.finish_and_clear();
    }
}

impl Observer for SearchProgress<'_> {
    fn observe(&mut self, progress: &Progress<'_>) {
        let pos = if self.count_asked {
            progress.evaluations
        } else {
            progress.unique_evaluations
        };
        if self.bar.length().is_some_and(|len| pos as u64 > len) {
            self.bar.set_length(pos as u64);
        }
        self.bar.set_position(pos as u64);
        if let Some(best) = progress.best {
            let locs = self.study.locations_of(&best.placement);
            self.bar.set_message(format!(
                "best {} (J = {})",
                placement_label(&locs),
                sig3(best.cost)
            ));
        }
    }
}
