//! The observer of a study run from Python: the progress bar, Ctrl-C
//! between batches, and a failed callback, both of which stop the search.

use pyo3::prelude::*;

use quell_cli::progress::SearchProgress;
use quell_search::{Iteration, Observer, Progress, Termination};
use quell_study::Study;

use crate::detach::Failure;
use crate::strategy::PYTHON_ERROR;

/// Watches a search run detached from the interpreter.
pub struct Watch<'a> {
    /// The CLI's bar, when asked for.
    progress: Option<SearchProgress<'a>>,
    failure: &'a Failure,
}

impl<'a> Watch<'a> {
    /// A watch on `study`'s run; `progress` shows the CLI's bar on a terminal.
    pub fn new(study: &'a Study, progress: bool, failure: &'a Failure) -> Self {
        Self {
            progress: progress.then(|| SearchProgress::new(study, true)),
            failure,
        }
    }

    /// Ends the progress bar.
    pub fn finish(self) {
        if let Some(p) = self.progress {
            p.finish();
        }
    }
}

impl Observer for Watch<'_> {
    fn observe(&mut self, progress: &Progress<'_>) {
        if let Some(p) = &mut self.progress {
            p.observe(progress);
        }
    }

    fn iteration(&mut self, iteration: &Iteration) {
        if let Some(p) = &mut self.progress {
            p.iteration(iteration);
        }
    }

    /// Stops after a batch in which a callback raised, or when a signal
    /// handler raises (Ctrl-C: `KeyboardInterrupt`), kept to be raised.
    fn stop(&mut self) -> Option<Termination> {
        if self.failure.is_set() {
            return Some(Termination::Custom(PYTHON_ERROR.into()));
        }
        match Python::attach(|py| py.check_signals()) {
            Ok(()) => None,
            Err(e) => {
                self.failure.set(e);
                Some(Termination::Custom("interrupted".into()))
            }
        }
    }
}
