//! The Python venv the reference scripts run in: created under `target/`
//! with `python3 -m venv` when missing, then the pinned requirements of
//! `scripts/reference/requirements.txt` installed with pip.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use super::error::{BenchCompareError, Result};

/// The venv's interpreter.
fn venv_python(venv: &Path) -> PathBuf {
    if cfg!(windows) {
        venv.join("Scripts").join("python.exe")
    } else {
        venv.join("bin").join("python")
    }
}

/// Creates the venv if it is missing and installs the pinned requirements;
/// returns the venv's interpreter.
pub(super) fn prepare(base_python: &Path, venv: &Path, root: &Path) -> Result<PathBuf> {
    let requirements = root
        .join("scripts")
        .join("reference")
        .join("requirements.txt");
    if let Err(source) = std::fs::metadata(&requirements) {
        return Err(BenchCompareError::Read {
            path: requirements,
            source,
        });
    }
    let python = venv_python(venv);
    if !python.exists() {
        check_python_version(base_python)?;
        eprintln!("bench-compare: creating venv at {}", venv.display());
        let status = Command::new(base_python)
            .arg("-m")
            .arg("venv")
            .arg(venv)
            .status()
            .map_err(|source| BenchCompareError::Spawn {
                program: base_python.display().to_string(),
                purpose: "to create the venv",
                hint: "install Python 3.11+ with its venv module, or pass --python PATH".into(),
                source,
            })?;
        if !status.success() {
            return Err(BenchCompareError::Failed {
                step: format!("`{} -m venv {}`", base_python.display(), venv.display()),
                status,
                hint: "on Debian/Ubuntu install the python3-venv package".into(),
            });
        }
    }
    eprintln!(
        "bench-compare: pip install -r {} (the first run downloads numpy, scipy, control)",
        requirements.display()
    );
    let status = Command::new(&python)
        .args([
            "-m",
            "pip",
            "install",
            "--quiet",
            "--disable-pip-version-check",
        ])
        .arg("-r")
        .arg(&requirements)
        .status()
        .map_err(|source| BenchCompareError::Spawn {
            program: python.display().to_string(),
            purpose: "the venv's Python, for pip",
            hint: format!("delete {} to have it rebuilt", venv.display()),
            source,
        })?;
    if !status.success() {
        return Err(BenchCompareError::Failed {
            step: "pip install".into(),
            status,
            hint: format!(
                "check the network or the package index; delete {} to rebuild the venv",
                venv.display()
            ),
        });
    }
    Ok(python)
}

/// Fails unless `python` runs and is 3.11 or later.
fn check_python_version(python: &Path) -> Result<()> {
    let out = Command::new(python)
        .args([
            "-c",
            "import sys; print('%d.%d' % sys.version_info[:2]); sys.exit(sys.version_info < (3, 11))",
        ])
        .stderr(Stdio::inherit())
        .output()
        .map_err(|source| BenchCompareError::Spawn {
            program: python.display().to_string(),
            purpose: "to create the venv",
            hint: "install Python 3.11+ or pass --python PATH".into(),
            source,
        })?;
    let version = String::from_utf8_lossy(&out.stdout).trim().to_string();
    match out.status.code() {
        Some(0) => Ok(()),
        Some(1) if !version.is_empty() => Err(BenchCompareError::OldPython {
            python: python.display().to_string(),
            version,
        }),
        _ => Err(BenchCompareError::Failed {
            step: format!("`{}` (version check)", python.display()),
            status: out.status,
            hint: "pass --python PATH to a working Python 3.11+".into(),
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn missing_python_is_a_clear_error() {
        let e = check_python_version(Path::new("/nonexistent/python3")).unwrap_err();
        let msg = e.to_string();
        assert!(msg.contains("cannot run `/nonexistent/python3`"), "{msg}");
        assert!(msg.contains("--python"), "{msg}");
    }
}
