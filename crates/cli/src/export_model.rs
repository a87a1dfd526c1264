//! `quell export-model --config C --out DIR` (and `cargo xtask export-model`): the physical M, K, F
//! (and C) of any plant as Matrix Market files, with a `config.json` that is
//! the same study reading them back through `plant.fe_model`.
//!
//! A beam's matrices are its FE model on the free DOFs (supports applied),
//! with `displacement_dofs` naming its transverse DOFs, so the exported
//! study reduces to the same modes and gives the same results. The folder
//! is written atomically; exit status 2 for an invalid config, 1 for I/O.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use quell_study::config::{self, PlantConfig};
use quell_study::output::Staging;
use quell_study::PAPER_CONFIG;

/// Arguments of `quell export-model` / `cargo xtask export-model`.
#[derive(clap::Args, Debug, Clone)]
pub struct Args {
    /// The study config (JSON); default: the paper's study.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Output folder for M.mtx, K.mtx, F.mtx, C.mtx (when the model has one) and config.json.
    #[arg(long)]
    pub out: PathBuf,
}

/// Exports and maps failures to exit statuses.
pub fn run(args: &Args) -> ExitCode {
    let (text, base, source) = match &args.config {
        None => (
            PAPER_CONFIG.to_string(),
            PathBuf::from("."),
            "the paper's study (embedded)".to_string(),
        ),
        Some(path) => match std::fs::read_to_string(path) {
            Ok(t) => (
                t,
                path.parent()
                    .map_or_else(|| PathBuf::from("."), Path::to_path_buf),
                path.display().to_string(),
            ),
            Err(e) => {
                eprintln!("error: cannot read config {}: {e}", path.display());
                return ExitCode::from(2);
            }
        },
    };
    let exported = config::parse(&text).and_then(|mut c| {
        // The whole study is validated, not only the plant.
        quell_study::Study::in_folder(c.clone(), &base)?;
        let e = c.plant.export(&base)?;
        c.plant = PlantConfig::FeModel(e.fe_model.clone());
        // A beam's static load names a node; the exported model numbers DOFs.
        c.simulation.initial_state = e.initial_state(&c.simulation.initial_state);
        Ok((c, e))
    });
    let (config, exported) = match exported {
        Ok(x) => x,
        Err(e) => {
            eprintln!("error: invalid config {source}: {e}");
            return ExitCode::from(2);
        }
    };
    match write(&args.out, &config, &exported) {
        Ok(dir) => {
            println!("wrote {}", dir.display());
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(1)
        }
    }
}

fn write(
    out: &Path,
    config: &config::Config,
    e: &config::Exported,
) -> Result<PathBuf, Box<dyn std::error::Error>> {
    let staging = Staging::replacing(out, &["config.json", "M.mtx"], "a previous model export")?;
    let dir = staging.path();
    quell_mtx::write_coordinate(&dir.join("M.mtx"), e.mass.as_ref(), true)?;
    quell_mtx::write_coordinate(&dir.join("K.mtx"), e.stiffness.as_ref(), true)?;
    quell_mtx::write_array(&dir.join("F.mtx"), e.influence.as_ref())?;
    if let Some(c) = &e.damping {
        quell_mtx::write_coordinate(&dir.join("C.mtx"), c.as_ref(), true)?;
    }
    staging.write("config.json", serde_json::to_string_pretty(config)?)?;
    Ok(staging.commit()?)
}
