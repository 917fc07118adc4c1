//! Atomic file output: every file is written to a temporary file in the target folder and
//! renamed into place, so a killed run never leaves a half-written file behind.

use std::io::Write;
use std::path::Path;

/// A file that could not be written: its path and why.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{path}: {message}")]
pub struct WriteError {
    pub path: String,
    pub message: String,
}

impl WriteError {
    fn new(path: impl std::fmt::Display, err: impl std::fmt::Display) -> Self {
        WriteError {
            path: path.to_string(),
            message: err.to_string(),
        }
    }
}

/// Writes `path` atomically with whatever `fill` writes.
pub fn write_atomic(
    path: &Path,
    fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<(), WriteError> {
    let parent = match path.parent() {
        Some(parent) if !parent.as_os_str().is_empty() => parent,
        _ => Path::new("."),
    };
    let display = path.display();
    let mut temp = tempfile::Builder::new()
        .prefix(".deltaspace-")
        .suffix(".partial")
        .tempfile_in(parent)
        .map_err(|err| WriteError::new(&display, err))?;
    {
        let mut writer = std::io::BufWriter::new(temp.as_file_mut());
        fill(&mut writer).map_err(|err| WriteError::new(&display, err))?;
        writer
            .flush()
            .map_err(|err| WriteError::new(&display, err))?;
    }
    // tempfile creates 0600; outputs are ordinary files others may read.
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        temp.as_file()
            .set_permissions(std::fs::Permissions::from_mode(0o644))
            .map_err(|err| WriteError::new(&display, err))?;
    }
    temp.as_file()
        .sync_all()
        .map_err(|err| WriteError::new(&display, err))?;
    temp.persist(path)
        .map_err(|err| WriteError::new(&display, err.error))?;
    Ok(())
}

/// Writes `bytes` to `path` atomically.
pub fn write_bytes_atomic(path: &Path, bytes: &[u8]) -> Result<(), WriteError> {
    write_atomic(path, |writer| writer.write_all(bytes))
}

/// Removes temporary files a killed earlier run left in `dir` (the `.deltaspace-*.partial`
/// names [`write_atomic`] uses); finished files are never touched.
pub fn remove_stale_partials(dir: &Path) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let name = entry.file_name();
        let name = name.to_string_lossy();
        if name.starts_with(".deltaspace-") && name.ends_with(".partial") {
            let _ = std::fs::remove_file(entry.path());
        }
    }
}
