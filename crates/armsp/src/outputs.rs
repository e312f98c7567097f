//! Writing a command's files into its `--out` directory without leaving anything
//! half-written: a new directory is filled under a temporary name and renamed into place; files
//! in an existing directory are each written to a temporary name and renamed.

use std::io::Write as _;
use std::path::{Path, PathBuf};

use crate::error::ArmspError;

fn out_err(path: &Path, e: impl std::fmt::Display) -> ArmspError {
    ArmspError::Output {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// Writes `bytes` to `path` atomically (temporary file + rename).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), ArmspError> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => std::path::PathBuf::from("."),
    };
    if !dir.is_dir() {
        return Err(out_err(
            path,
            format!("directory {} does not exist", dir.display()),
        ));
    }
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    let tmp = dir.join(format!(".{name}.tmp-{}", std::process::id()));
    let result = (|| -> std::io::Result<()> {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if let Err(e) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(out_err(path, e));
    }
    Ok(())
}

/// Writes a figure (PNG or SVG by extension) atomically.
pub fn write_figure(path: &Path, fig: &armsp_viz::Figure) -> Result<(), ArmspError> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let bytes = match ext.as_deref() {
        Some("png") => fig.to_png()?,
        Some("svg") => fig.to_svg().into_bytes(),
        _ => return Err(out_err(path, "figures are written as .png or .svg")),
    };
    write_atomic(path, &bytes)
}

/// Encodes an 8-bit greyscale image as PNG.
pub fn gray_png(width: usize, height: usize, pixels: &[u8]) -> Result<Vec<u8>, ArmspError> {
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, width as u32, height as u32);
        enc.set_color(png::ColorType::Grayscale);
        enc.set_depth(png::BitDepth::Eight);
        let mut w = enc
            .write_header()
            .map_err(|e| out_err(Path::new("png"), e))?;
        w.write_image_data(pixels)
            .map_err(|e| out_err(Path::new("png"), e))?;
    }
    Ok(out)
}

/// The form of the pictures a command writes into its `--out` directory (`--pictures`, the
/// same flag on every subcommand that draws).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum Pictures {
    /// Raster pictures (`.png`).
    #[default]
    Png,
    /// Vector pictures (`.svg`).
    Svg,
    /// No pictures: data files only.
    None,
}

impl Pictures {
    /// The file extension, `None` when no pictures are written.
    pub fn extension(self) -> Option<&'static str> {
        match self {
            Pictures::Png => Some("png"),
            Pictures::Svg => Some("svg"),
            Pictures::None => None,
        }
    }
}

/// An output directory being written.
pub struct OutDir {
    target: PathBuf,
    staging: Option<PathBuf>,
    pictures: Pictures,
}

impl OutDir {
    /// Prepares `dir` for writing, with PNG pictures; errors at once when it cannot be written.
    pub fn prepare(dir: &Path) -> Result<OutDir, ArmspError> {
        OutDir::with_pictures(dir, Pictures::Png)
    }

    /// Prepares `dir` for writing with pictures in the form `pictures`; errors at once when it
    /// cannot be written.
    pub fn with_pictures(dir: &Path, pictures: Pictures) -> Result<OutDir, ArmspError> {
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
                pictures,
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
            pictures,
        })
    }

    fn path(&self, name: &str) -> PathBuf {
        self.staging.as_ref().unwrap_or(&self.target).join(name)
    }

    /// Writes one file.
    pub fn write(&self, name: &str, bytes: &[u8]) -> Result<(), ArmspError> {
        write_atomic(&self.path(name), bytes)
    }

    /// The form of the pictures.
    pub fn pictures(&self) -> Pictures {
        self.pictures
    }

    /// Draws and writes the picture `stem.png` or `stem.svg` (nothing, and `draw` is not
    /// called, with [`Pictures::None`]); returns the file name written.
    pub fn figure(
        &self,
        stem: &str,
        draw: impl FnOnce() -> armsp_viz::Figure,
    ) -> Result<Option<String>, ArmspError> {
        let Some(ext) = self.pictures.extension() else {
            return Ok(None);
        };
        let name = format!("{stem}.{ext}");
        write_figure(&self.path(&name), &draw())?;
        Ok(Some(name))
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn atomic_write_replaces_and_cleans_up() {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("a.txt");
        write_atomic(&p, b"one").unwrap();
        write_atomic(&p, b"two").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"two");
        assert_eq!(
            std::fs::read_dir(d.path()).unwrap().count(),
            1,
            "no temporary left"
        );
        let e = write_atomic(&d.path().join("missing/a.txt"), b"x").unwrap_err();
        assert!(e.to_string().contains("does not exist"), "{e}");
    }
}
