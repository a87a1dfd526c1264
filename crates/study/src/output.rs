//! Writing an output folder all at once.
//!
//! Everything is written to a temporary folder beside the destination, which
//! is moved into place only when complete: a failed run leaves no
//! half-written output. An existing destination is replaced only if it holds
//! a previous study (a results.json); any other non-empty folder is refused.

use std::fs;
use std::path::{Path, PathBuf};

use crate::{Result, StudyError};

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> StudyError + '_ {
    move |source| StudyError::Io {
        path: path.display().to_string(),
        source,
    }
}

/// A folder being filled; [`Staging::commit`] moves it into place.
#[derive(Debug)]
pub struct Staging {
    tmp: PathBuf,
    dest: PathBuf,
    committed: bool,
}

impl Staging {
    /// Checks that `dest` may be (re)placed and creates the temporary folder beside it.
    pub fn new(dest: &Path) -> Result<Self> {
        Self::replacing(dest, &["results.json"], "a previous study output")
    }

    /// [`Staging::new`] for other outputs: an existing `dest` is replaced only
    /// when empty or when it holds every file of `markers` (`what` names
    /// such a folder in the refusal).
    pub fn replacing(dest: &Path, markers: &[&str], what: &str) -> Result<Self> {
        if dest.exists() {
            let is_dir = dest.is_dir();
            let empty = is_dir && fs::read_dir(dest).map_err(io(dest))?.next().is_none();
            let ours = markers.iter().all(|m| dest.join(m).is_file());
            if !is_dir || !(empty || ours) {
                return Err(StudyError::Io {
                    path: dest.display().to_string(),
                    source: std::io::Error::new(
                        std::io::ErrorKind::AlreadyExists,
                        format!(
                            "exists and is not {what} (no {}); refusing to replace it",
                            markers.join(", ")
                        ),
                    ),
                });
            }
        }
        let parent = dest
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        fs::create_dir_all(parent).map_err(io(parent))?;
        let name = dest
            .file_name()
            .map_or("out".into(), |n| n.to_string_lossy().into_owned());
        let tmp = parent.join(format!(".{name}.tmp-{}", std::process::id()));
        if tmp.exists() {
            fs::remove_dir_all(&tmp).map_err(io(&tmp))?;
        }
        fs::create_dir_all(&tmp).map_err(io(&tmp))?;
        Ok(Self {
            tmp,
            dest: dest.to_path_buf(),
            committed: false,
        })
    }

    /// Where to write: the temporary folder.
    pub fn path(&self) -> &Path {
        &self.tmp
    }

    /// Writes `contents` to `relative` inside the staging folder, creating sub-folders.
    pub fn write(&self, relative: &str, contents: impl AsRef<[u8]>) -> Result<()> {
        let path = self.tmp.join(relative);
        if let Some(parent) = path.parent() {
            fs::create_dir_all(parent).map_err(io(parent))?;
        }
        fs::write(&path, contents).map_err(io(&path))
    }

    /// Moves the finished folder to the destination, replacing a previous study.
    pub fn commit(mut self) -> Result<PathBuf> {
        if self.dest.exists() {
            let old = self.tmp.with_extension("old");
            fs::rename(&self.dest, &old).map_err(io(&self.dest))?;
            fs::rename(&self.tmp, &self.dest).map_err(io(&self.dest))?;
            fs::remove_dir_all(&old).map_err(io(&old))?;
        } else {
            fs::rename(&self.tmp, &self.dest).map_err(io(&self.dest))?;
        }
        self.committed = true;
        Ok(self.dest.clone())
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        if !self.committed {
            // Best effort: an abandoned staging folder must not look like output.
            let _ = fs::remove_dir_all(&self.tmp);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn staged_output_appears_only_on_commit() {
        let root = tempfile::tempdir().unwrap();
        let dest = root.path().join("out");
        let s = Staging::new(&dest).unwrap();
        s.write("results.json", "{}").unwrap();
        s.write("figures/a.svg", "<svg/>").unwrap();
        assert!(!dest.exists());
        s.commit().unwrap();
        assert!(dest.join("figures/a.svg").is_file());
        // A second run replaces the first.
        let s = Staging::new(&dest).unwrap();
        s.write("results.json", "{\"second\":1}").unwrap();
        s.commit().unwrap();
        assert!(!dest.join("figures").exists());
        // Dropped without commit: nothing changes, nothing left behind.
        let s = Staging::new(&dest).unwrap();
        s.write("results.json", "partial").unwrap();
        drop(s);
        assert_eq!(
            fs::read_to_string(dest.join("results.json")).unwrap(),
            "{\"second\":1}"
        );
        assert_eq!(fs::read_dir(root.path()).unwrap().count(), 1);
    }

    #[test]
    fn refuses_to_replace_foreign_folders() {
        let root = tempfile::tempdir().unwrap();
        let dest = root.path().join("mine");
        fs::create_dir_all(&dest).unwrap();
        fs::write(dest.join("thesis.tex"), "precious").unwrap();
        assert!(Staging::new(&dest).is_err());
        assert!(dest.join("thesis.tex").is_file());
    }
}
