//! Durable results under `results/<scenario>/`. A run writes into a staging folder next to
//! the target and swaps it in only when everything succeeded, so a failed run never leaves
//! half-written or mixed results; each file is also written atomically (temp, then rename).
//!
//! Written here: the staging-and-swap of a whole folder is a few lines over `std::fs`; the
//! crates for atomic writes (e.g. `tempfile`'s persist) cover single files only.

use std::path::{Path, PathBuf};

use crate::error::{Error, Result};

/// Write `bytes` to `path` through a temporary file in the same folder, then rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let file_name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = path.with_file_name(format!(".{file_name}.tmp"));
    std::fs::write(&tmp, bytes).map_err(|e| Error::io(&tmp, "writing", e))?;
    std::fs::rename(&tmp, path).map_err(|e| Error::io(path, "renaming into place", e))
}

/// A results folder being written.
pub struct ResultsDir {
    target: PathBuf,
    staging: PathBuf,
}

impl ResultsDir {
    /// Start writing `out/<name>/` (staged in `out/.<name>.staging/`).
    pub fn create(out: &Path, name: &str) -> Result<Self> {
        std::fs::create_dir_all(out)
            .map_err(|e| Error::io(out, "creating the output folder", e))?;
        let target = out.join(name);
        let staging = out.join(format!(".{name}.staging"));
        if staging.exists() {
            std::fs::remove_dir_all(&staging)
                .map_err(|e| Error::io(&staging, "clearing a stale staging folder", e))?;
        }
        std::fs::create_dir_all(&staging).map_err(|e| Error::io(&staging, "creating", e))?;
        Ok(Self { target, staging })
    }

    /// Where a file of this run is written now.
    pub fn staged(&self, file: &str) -> PathBuf {
        self.staging.join(file)
    }

    /// The final folder.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Write one file of the run (`file` may name a subfolder, e.g. `models/q1.json`).
    pub fn write(&self, file: &str, bytes: &[u8]) -> Result<()> {
        let path = self.staged(file);
        if let Some(dir) = path.parent() {
            std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, "creating", e))?;
        }
        write_atomic(&path, bytes)
    }

    /// Replace the target folder by the staged one.
    pub fn commit(self) -> Result<PathBuf> {
        let old = self.target.with_file_name(format!(
            ".{}.old",
            self.target
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default()
        ));
        if old.exists() {
            std::fs::remove_dir_all(&old).map_err(|e| Error::io(&old, "removing", e))?;
        }
        if self.target.exists() {
            std::fs::rename(&self.target, &old)
                .map_err(|e| Error::io(&self.target, "moving the previous results aside", e))?;
        }
        std::fs::rename(&self.staging, &self.target)
            .map_err(|e| Error::io(&self.target, "moving the new results into place", e))?;
        if old.exists() {
            std::fs::remove_dir_all(&old)
                .map_err(|e| Error::io(&old, "removing the previous results", e))?;
        }
        Ok(self.target)
    }

    /// Drop the staged files of a run that wrote nothing worth keeping.
    pub fn discard(self) {
        // Best effort: a stale staging folder is cleared by the next run anyway.
        let _ = std::fs::remove_dir_all(&self.staging);
    }

    /// Keep a failed run's files for diagnosis in `out/<name>.failed/`, leaving the last good
    /// results untouched. Returns where they went.
    pub fn abandon(self) -> Option<PathBuf> {
        let failed = self.target.with_file_name(format!(
            "{}.failed",
            self.target
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default()
        ));
        if failed.exists() && std::fs::remove_dir_all(&failed).is_err() {
            return None;
        }
        std::fs::rename(&self.staging, &failed).ok().map(|_| failed)
    }
}
