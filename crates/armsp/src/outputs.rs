//! Writing a mission's files into an output directory without leaving anything half-written:
//! a new directory is filled under a temporary name and renamed into place; files in an
//! existing directory are each written to a temporary name and renamed.

use std::path::{Path, PathBuf};

use crate::error::ArmspError;
use crate::output::write_atomic;

/// An output directory being written.
pub struct OutDir {
    target: PathBuf,
    staging: Option<PathBuf>,
}

impl OutDir {
    /// Prepares `dir` for writing; errors at once when it cannot be written.
    pub fn prepare(dir: &Path) -> Result<OutDir, ArmspError> {
        let err = |m: String| ArmspError::Output {
            path: dir.display().to_string(),
            message: m,
        };
        if dir.exists() {
            if !dir.is_dir() {
                return Err(err("exists and is not a directory".into()));
            }
            let probe = dir.join(format!(".armsp-write-test-{}", std::process::id()));
            std::fs::write(&probe, b"").map_err(|e| err(format!("cannot be written: {e}")))?;
            let _ = std::fs::remove_file(&probe);
            return Ok(OutDir {
                target: dir.to_path_buf(),
                staging: None,
            });
        }
        let parent = dir
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .map(Path::to_path_buf)
            .unwrap_or_else(|| PathBuf::from("."));
        if !parent.is_dir() {
            return Err(err(format!(
                "its parent {} does not exist",
                parent.display()
            )));
        }
        let name = dir
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "out".into());
        let staging = parent.join(format!(".{name}.tmp-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&staging);
        std::fs::create_dir(&staging).map_err(|e| err(format!("cannot be created: {e}")))?;
        Ok(OutDir {
            target: dir.to_path_buf(),
            staging: Some(staging),
        })
    }

    fn path(&self, name: &str) -> PathBuf {
        self.staging.as_ref().unwrap_or(&self.target).join(name)
    }

    /// Writes one file.
    pub fn write(&self, name: &str, bytes: &[u8]) -> Result<(), ArmspError> {
        write_atomic(&self.path(name), bytes)
    }

    /// Writes a figure.
    pub fn figure(&self, name: &str, fig: &armsp_viz::Figure) -> Result<(), ArmspError> {
        crate::output::write_figure(&self.path(name), fig)
    }

    /// Finishes: a staged directory is renamed into place.
    pub fn commit(self) -> Result<PathBuf, ArmspError> {
        if let Some(st) = &self.staging {
            std::fs::rename(st, &self.target).map_err(|e| ArmspError::Output {
                path: self.target.display().to_string(),
                message: e.to_string(),
            })?;
        }
        Ok(self.target.clone())
    }
}

impl Drop for OutDir {
    fn drop(&mut self) {
        if let Some(st) = &self.staging {
            if st.exists() {
                let _ = std::fs::remove_dir_all(st);
            }
        }
    }
}
