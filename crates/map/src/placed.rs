//! A new file written by position: the streamed exports, whose every array lies at an offset
//! fixed once the header is known, so that each slab's samples go to their place as the slab
//! is done. Like every output ([`crate::write_atomic`]) it is a temporary beside its path,
//! renamed there only once whole: a run that fails or is killed leaves no part of it under
//! the final name.

use std::io::{Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use crate::output::{follow_dangling, persist, temporary_beside};
use crate::WriteError;

/// A file being written by position (see the module's documentation).
pub(crate) struct PlacedFile {
    temp: tempfile::NamedTempFile,
    target: PathBuf,
    /// The mode of the file it replaces (none for a new file).
    permissions: Option<std::fs::Permissions>,
    display: String,
}

impl PlacedFile {
    /// The temporary for `path`. A regular file there (or at the end of the symlinks it
    /// names) is replaced once this one is whole, keeping its mode; a free name is created.
    /// A folder, a device, a FIFO or a socket is refused: a file written by position is not
    /// a stream.
    pub fn create(path: &Path) -> Result<Self, WriteError> {
        let display = path.display().to_string();
        let fail = |err: std::io::Error| WriteError::new(&display, err);
        let (target, permissions) = match std::fs::metadata(path) {
            Ok(meta) if meta.is_file() => (
                std::fs::canonicalize(path).map_err(fail)?,
                Some(meta.permissions()),
            ),
            Ok(_) => {
                return Err(WriteError::new(
                    &display,
                    "is not a regular file; an export written slab by slab needs one",
                ))
            }
            Err(err) if err.kind() == std::io::ErrorKind::NotFound => {
                (follow_dangling(path).map_err(fail)?, None)
            }
            Err(err) => return Err(fail(err)),
        };
        let temp = temporary_beside(&target).map_err(fail)?;
        Ok(PlacedFile {
            temp,
            target,
            permissions,
            display,
        })
    }

    /// Writes what `fill` writes at byte `offset` (after the end, the gap reads as zeros
    /// until written).
    pub fn write_at(
        &mut self,
        offset: u64,
        fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
    ) -> Result<(), WriteError> {
        let mut file = self.temp.as_file();
        file.seek(SeekFrom::Start(offset))
            .and_then(|_| fill(&mut file))
            .map_err(|err| WriteError::new(&self.display, err))
    }

    /// Renames the whole file to its path.
    pub fn persist(self) -> Result<(), WriteError> {
        persist(self.temp, &self.target, self.permissions)
            .map_err(|err| WriteError::new(&self.display, err))
    }
}
