//! Writing outputs safely: every file goes to a temporary name in its directory and is renamed
//! into place, so that a failed run leaves nothing half-written.

use std::io::Write as _;
use std::path::Path;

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

/// Writes pretty JSON atomically.
pub fn write_json<T: serde::Serialize>(path: &Path, value: &T) -> Result<(), ArmspError> {
    let text = serde_json::to_string_pretty(value).map_err(|e| out_err(path, e))?;
    write_atomic(path, text.as_bytes())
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
