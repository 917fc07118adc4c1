//! The one write path of every output file, and the temporaries it leaves when killed.
//!
//! [`write_atomic`] writes what a path names:
//! - a regular file, or nothing yet: a temporary file beside it, renamed over it when whole,
//!   so that a killed run never leaves a half-written file under the final name;
//! - a symlink: followed (a chain of them too, dangling or not), so that its target is
//!   replaced and the link stays a link;
//! - a device, a FIFO or a socket: written in place, as a stream (`/dev/null` stays a
//!   device, a FIFO stays a FIFO);
//! - a folder: refused.
//!
//! Every temporary deltaspace makes (these files, and the half-built map folders of
//! `crate::swap`) is named `.deltaspace-<pid>-….partial`, `<pid>` the writer's process id.
//! [`remove_stale_partials`] removes those of writers that are no longer running, and
//! [`write_atomic`] calls it once per process for each folder it writes into: a killed run's
//! leftovers go with the next run that writes there. A temporary of a live writer, or one
//! whose name holds no process id, is never touched.

use std::collections::HashSet;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// A file that could not be written: its path and why.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{path}: {message}")]
pub struct WriteError {
    pub path: String,
    pub message: String,
}

impl WriteError {
    pub(crate) fn new(path: impl std::fmt::Display, err: impl std::fmt::Display) -> Self {
        WriteError {
            path: path.to_string(),
            message: err.to_string(),
        }
    }
}

/// The start of every temporary's name.
const TEMP_PREFIX: &str = ".deltaspace-";
/// The end of every temporary's name.
const TEMP_SUFFIX: &str = ".partial";
/// Symlinks followed before giving up, as the kernel does (its MAXSYMLINKS).
const MAX_LINKS: usize = 40;

/// The prefix of this process's temporaries: `.deltaspace-<pid>-`.
pub(crate) fn temp_prefix() -> String {
    format!("{TEMP_PREFIX}{}-", std::process::id())
}

/// Whether `name` is a temporary of [`temp_prefix`]'s form: the writer's pid, if so.
fn temp_writer(name: &str) -> Option<u32> {
    let rest = name.strip_prefix(TEMP_PREFIX)?.strip_suffix(TEMP_SUFFIX)?;
    let (pid, _) = rest.split_once('-')?;
    pid.parse().ok()
}

/// Whether `name` is any deltaspace temporary (this format or an older one without a pid).
pub(crate) fn is_temporary(name: &str) -> bool {
    name.starts_with(TEMP_PREFIX) && name.ends_with(TEMP_SUFFIX)
}

/// Whether the process `pid` has ended (`false` when unsure: it may be running).
fn writer_is_dead(pid: u32) -> bool {
    if pid == std::process::id() {
        return false;
    }
    #[cfg(unix)]
    {
        let Ok(pid) = libc::pid_t::try_from(pid) else {
            return false;
        };
        if pid <= 0 {
            return false;
        }
        // SAFETY: signal 0 sends nothing; it only asks whether the process exists.
        let sent = unsafe { libc::kill(pid, 0) };
        sent == -1 && std::io::Error::last_os_error().raw_os_error() == Some(libc::ESRCH)
    }
    #[cfg(not(unix))]
    {
        false
    }
}

/// Writes `path` with whatever `fill` writes: atomically for a file, in place for a device
/// or FIFO, through symlinks to their target (see the module's documentation).
pub fn write_atomic(
    path: &Path,
    fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<(), WriteError> {
    let display = path.display();
    match std::fs::metadata(path) {
        Ok(meta) if meta.is_dir() => Err(WriteError::new(
            &display,
            "is a folder; expected a file path",
        )),
        Ok(meta) if meta.is_file() => {
            let is_link = std::fs::symlink_metadata(path).is_ok_and(|m| m.file_type().is_symlink());
            let target = if is_link {
                std::fs::canonicalize(path).map_err(|err| WriteError::new(&display, err))?
            } else {
                path.to_path_buf()
            };
            replace(&target, Some(meta.permissions()), &display, fill)
        }
        // A device, a FIFO or a socket: the kernel follows any links on the way.
        Ok(_) => write_in_place(path, &display, fill),
        Err(err) if err.kind() == std::io::ErrorKind::NotFound => {
            let target = follow_dangling(path).map_err(|err| WriteError::new(&display, err))?;
            replace(&target, None, &display, fill)
        }
        Err(err) => Err(WriteError::new(&display, err)),
    }
}

/// Where a path that does not exist will be created: itself, or the end of the chain of
/// (dangling) symlinks it names.
pub(crate) fn follow_dangling(path: &Path) -> std::io::Result<PathBuf> {
    let mut current = path.to_path_buf();
    for _ in 0..MAX_LINKS {
        match std::fs::symlink_metadata(&current) {
            Ok(meta) if meta.file_type().is_symlink() => {
                let link = std::fs::read_link(&current)?;
                current = if link.is_absolute() {
                    link
                } else {
                    parent_of(&current).join(link)
                };
            }
            _ => return Ok(current),
        }
    }
    Err(std::io::Error::other(format!(
        "more than {MAX_LINKS} symbolic links in a chain"
    )))
}

/// `std::fs::create_dir_all(dir)`, saying so where `dir` or a folder above it is a file
/// (the OS says only "File exists" or "Not a directory").
pub(crate) fn create_folder(dir: &Path) -> std::io::Result<()> {
    if let Some(file) = dir
        .ancestors()
        .find(|path| std::fs::metadata(path).is_ok_and(|meta| !meta.is_dir()))
    {
        let message = if file == dir {
            "a file, not a folder".to_string()
        } else {
            format!("{} is a file, not a folder", file.display())
        };
        return Err(std::io::Error::new(
            std::io::ErrorKind::AlreadyExists,
            message,
        ));
    }
    std::fs::create_dir_all(dir)
}

/// The folder `path` sits in (`.` for a bare name).
pub(crate) fn parent_of(path: &Path) -> &Path {
    match path.parent() {
        Some(parent) if !parent.as_os_str().is_empty() => parent,
        _ => Path::new("."),
    }
}

/// Streams into an existing device, FIFO or socket.
fn write_in_place(
    path: &Path,
    display: &std::path::Display,
    fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<(), WriteError> {
    let file = std::fs::OpenOptions::new()
        .write(true)
        .open(path)
        .map_err(|err| WriteError::new(display, err))?;
    let mut writer = std::io::BufWriter::new(file);
    fill(&mut writer).map_err(|err| WriteError::new(display, err))?;
    writer.flush().map_err(|err| WriteError::new(display, err))
}

/// Writes a temporary beside the regular file (or free name) `target` and renames it over,
/// or, while a [`FileSet`] is open on this thread, leaves the rename to its commit.
fn replace(
    target: &Path,
    permissions: Option<std::fs::Permissions>,
    display: &std::path::Display,
    fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<(), WriteError> {
    let mut temp = temporary_beside(target).map_err(|err| WriteError::new(display, err))?;
    {
        let mut writer = std::io::BufWriter::new(temp.as_file_mut());
        fill(&mut writer).map_err(|err| WriteError::new(display, err))?;
        writer
            .flush()
            .map_err(|err| WriteError::new(display, err))?;
    }
    // Whole on disk before it waits: a set's commit then only renames.
    seal(&temp, permissions).map_err(|err| WriteError::new(display, err))?;
    let staged = Staged {
        temp,
        target: target.to_path_buf(),
        display: display.to_string(),
    };
    // Kept by the open set, or renamed now.
    let unkept = OPEN_SET.with(|set| match set.borrow().as_ref() {
        Some(files) => {
            lock(files).push(staged);
            None
        }
        None => Some(staged),
    });
    unkept.map_or(Ok(()), Staged::persist)
}

/// A whole, synced temporary and the file it is to replace.
#[derive(Debug)]
struct Staged {
    temp: tempfile::NamedTempFile,
    target: PathBuf,
    display: String,
}

impl Staged {
    fn persist(self) -> Result<(), WriteError> {
        self.temp
            .persist(&self.target)
            .map(|_| ())
            .map_err(|err| WriteError::new(&self.display, err.error))
    }
}

/// The files of a [`FileSet`], whole and waiting for its commit; shared with the threads that
/// join it ([`FileSetShare`]).
type SetFiles = std::sync::Arc<std::sync::Mutex<Vec<Staged>>>;

thread_local! {
    /// The set this thread writes into, if any.
    static OPEN_SET: std::cell::RefCell<Option<SetFiles>> = const { std::cell::RefCell::new(None) };
}

fn lock(files: &SetFiles) -> std::sync::MutexGuard<'_, Vec<Staged>> {
    // A writer that panicked left whole entries only: the list stays usable.
    files
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
}

/// Output files replaced as one set (a command's folder of results, e.g. `traj`'s).
///
/// While a set is open on a thread, [`write_atomic`] there writes each file to its temporary
/// as always but renames none; [`FileSet::commit`] renames them all, one after another, once
/// every one is whole. A set dropped before its commit (a failure on the way) removes its
/// temporaries, so the files it would have replaced stay as they were: never some new and
/// some old. Devices, FIFOs and sockets are streams and are written at once. A set opened
/// while another is open on the thread joins it: the outer one commits. A thread the command
/// starts to write files (the figures' writer) joins the set through [`FileSetShare`].
#[derive(Debug)]
pub(crate) struct FileSet {
    outer: bool,
    /// How many files the open set held when this one opened: an inner set dropped
    /// uncommitted discards what it added, not the outer set's.
    start: usize,
    committed: bool,
    // Bound to its thread, as its files are.
    _thread: std::marker::PhantomData<*const ()>,
}

impl FileSet {
    pub(crate) fn open() -> FileSet {
        let (outer, start) = OPEN_SET.with(|set| {
            let mut set = set.borrow_mut();
            match set.as_ref() {
                Some(files) => (false, lock(files).len()),
                None => {
                    *set = Some(SetFiles::default());
                    (true, 0)
                }
            }
        });
        FileSet {
            outer,
            start,
            committed: false,
            _thread: std::marker::PhantomData,
        }
    }

    /// Renames every file of the set into place, in the order they were written (an inner
    /// set's wait for the outer set's commit).
    pub(crate) fn commit(mut self) -> Result<(), WriteError> {
        self.committed = true;
        if !self.outer {
            return Ok(());
        }
        let files = OPEN_SET
            .with(|set| set.borrow_mut().take())
            .map(|files| std::mem::take(&mut *lock(&files)))
            .unwrap_or_default();
        files.into_iter().try_for_each(Staged::persist)
    }
}

impl Drop for FileSet {
    fn drop(&mut self) {
        if self.committed {
            return;
        }
        // Uncommitted: its temporaries go (NamedTempFile removes itself).
        OPEN_SET.with(|set| {
            let mut set = set.borrow_mut();
            match (self.outer, set.as_ref()) {
                (true, Some(files)) => {
                    lock(files).clear();
                    set.take();
                }
                (false, Some(files)) => lock(files).truncate(self.start),
                (_, None) => {}
            }
        });
    }
}

/// The [`FileSet`] open on a thread, for a thread it starts to write files as well: that
/// thread's writes then wait for the set's commit too (a thread with nothing to join
/// renames each file when whole, as without a set).
#[derive(Debug, Clone, Default)]
pub struct FileSetShare(Option<SetFiles>);

impl FileSetShare {
    /// The set open on the calling thread, if any.
    pub fn current() -> Self {
        FileSetShare(OPEN_SET.with(|set| set.borrow().clone()))
    }

    /// Makes the calling thread write into the set until the guard is dropped.
    pub fn join(self) -> JoinedFileSet {
        let previous = OPEN_SET.with(|set| std::mem::replace(&mut *set.borrow_mut(), self.0));
        JoinedFileSet {
            previous,
            _thread: std::marker::PhantomData,
        }
    }
}

/// A thread's membership of a [`FileSet`] ([`FileSetShare::join`]).
#[derive(Debug)]
pub struct JoinedFileSet {
    previous: Option<SetFiles>,
    _thread: std::marker::PhantomData<*const ()>,
}

impl Drop for JoinedFileSet {
    fn drop(&mut self) {
        let previous = self.previous.take();
        OPEN_SET.with(|set| *set.borrow_mut() = previous);
    }
}

/// An empty temporary in the folder of `target`, named as this process's
/// ([`temp_prefix`]); the folder's stale temporaries go first ([`remove_stale_partials`]).
pub(crate) fn temporary_beside(target: &Path) -> std::io::Result<tempfile::NamedTempFile> {
    let parent = parent_of(target);
    clean_once(parent);
    tempfile::Builder::new()
        .prefix(&temp_prefix())
        .suffix(TEMP_SUFFIX)
        .tempfile_in(parent)
}

/// Gives the whole temporary `temp` the mode of the file it replaces (`permissions`; a new
/// file 0644), syncs it ([`seal`]) and renames it to `target`.
pub(crate) fn persist(
    temp: tempfile::NamedTempFile,
    target: &Path,
    permissions: Option<std::fs::Permissions>,
) -> std::io::Result<()> {
    seal(&temp, permissions)?;
    temp.persist(target).map_err(|err| err.error)?;
    Ok(())
}

/// Gives the whole temporary `temp` its final mode and syncs it to disk.
fn seal(
    temp: &tempfile::NamedTempFile,
    permissions: Option<std::fs::Permissions>,
) -> std::io::Result<()> {
    // tempfile creates 0600: a new output is an ordinary file others may read, and a
    // replaced one keeps its mode.
    let permissions = match permissions {
        Some(permissions) => Some(permissions),
        #[cfg(unix)]
        None => {
            use std::os::unix::fs::PermissionsExt;
            Some(std::fs::Permissions::from_mode(0o644))
        }
        #[cfg(not(unix))]
        None => None,
    };
    if let Some(permissions) = permissions {
        temp.as_file().set_permissions(permissions)?;
    }
    temp.as_file().sync_all()
}

/// Runs [`remove_stale_partials`] on `dir` the first time this process writes there.
fn clean_once(dir: &Path) {
    static CLEANED: Mutex<Option<HashSet<PathBuf>>> = Mutex::new(None);
    let first = match CLEANED.lock() {
        Ok(mut cleaned) => cleaned
            .get_or_insert_with(HashSet::new)
            .insert(dir.to_path_buf()),
        Err(_) => false,
    };
    if first {
        remove_stale_partials(dir);
    }
}

/// Writes `bytes` to `path` atomically (see [`write_atomic`]).
pub fn write_bytes_atomic(path: &Path, bytes: &[u8]) -> Result<(), WriteError> {
    write_atomic(path, |writer| writer.write_all(bytes))
}

/// Removes the temporaries in `dir` (files, and half-built folders) whose writer is no
/// longer running; finished files and live writers' temporaries are never touched.
pub fn remove_stale_partials(dir: &Path) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let name = entry.file_name();
        let Some(pid) = name.to_str().and_then(temp_writer) else {
            continue;
        };
        if !writer_is_dead(pid) {
            continue;
        }
        let path = entry.path();
        let is_dir = entry.file_type().is_ok_and(|kind| kind.is_dir());
        let _ = if is_dir {
            std::fs::remove_dir_all(&path)
        } else {
            std::fs::remove_file(&path)
        };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn temporaries_name_their_writer() {
        let name = format!("{}abc123{TEMP_SUFFIX}", temp_prefix());
        assert_eq!(temp_writer(&name), Some(std::process::id()));
        assert!(is_temporary(&name));
        assert_eq!(temp_writer(".deltaspace-XyZ12.partial"), None);
        assert!(is_temporary(".deltaspace-XyZ12.partial"));
        assert_eq!(temp_writer("summary.json"), None);
        assert!(!writer_is_dead(std::process::id()));
    }

    #[test]
    fn only_dead_writers_temporaries_are_removed() {
        let dir = tempfile::tempdir().unwrap();
        // A child that has exited and been waited for: its pid names a dead writer.
        let mut child = std::process::Command::new("true").spawn().unwrap();
        let dead = child.id();
        child.wait().unwrap();
        let dead_file = dir.path().join(format!(".deltaspace-{dead}-a.partial"));
        let dead_dir = dir.path().join(format!(".deltaspace-{dead}-b.partial"));
        let live = dir.path().join(format!("{}c.partial", temp_prefix()));
        let legacy = dir.path().join(".deltaspace-AbC.partial");
        std::fs::write(&dead_file, "x").unwrap();
        std::fs::create_dir(&dead_dir).unwrap();
        std::fs::write(dead_dir.join("inside"), "x").unwrap();
        std::fs::write(&live, "x").unwrap();
        std::fs::write(&legacy, "x").unwrap();
        remove_stale_partials(dir.path());
        assert!(!dead_file.exists() && !dead_dir.exists());
        assert!(live.exists() && legacy.exists());
    }

    /// A file set renames its files only at its commit; dropped before, it leaves the old
    /// files and no temporary; a set opened inside another joins it.
    #[test]
    fn a_file_set_replaces_all_of_its_files_or_none() {
        let dir = tempfile::tempdir().unwrap();
        let (a, b) = (dir.path().join("a"), dir.path().join("b"));
        write_bytes_atomic(&a, b"old a").unwrap();
        write_bytes_atomic(&b, b"old b").unwrap();
        let listing = || -> Vec<String> {
            let mut names: Vec<String> = std::fs::read_dir(dir.path())
                .unwrap()
                .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
                .collect();
            names.sort();
            names
        };
        {
            let _set = FileSet::open();
            write_bytes_atomic(&a, b"new a").unwrap();
            assert_eq!(
                std::fs::read(&a).unwrap(),
                b"old a",
                "renamed before the commit"
            );
            // b fails: the set is dropped uncommitted.
            assert!(write_bytes_atomic(dir.path(), b"x").is_err());
        }
        assert_eq!(std::fs::read(&a).unwrap(), b"old a");
        assert_eq!(listing(), ["a", "b"], "a temporary was left");
        let set = FileSet::open();
        write_bytes_atomic(&a, b"new a").unwrap();
        {
            // An inner set that fails takes its files with it, not the outer set's.
            let _failed = FileSet::open();
            write_bytes_atomic(&dir.path().join("c"), b"lost").unwrap();
        }
        let inner = FileSet::open();
        write_bytes_atomic(&b, b"new b").unwrap();
        inner.commit().unwrap();
        assert_eq!(
            std::fs::read(&b).unwrap(),
            b"old b",
            "the inner set committed"
        );
        set.commit().unwrap();
        assert_eq!(std::fs::read(&a).unwrap(), b"new a");
        assert_eq!(std::fs::read(&b).unwrap(), b"new b");
        assert_eq!(listing(), ["a", "b"]);
        // A thread that joins the set writes into it; its file waits for the commit too.
        let set = FileSet::open();
        let share = FileSetShare::current();
        let c = dir.path().join("c");
        std::thread::scope(|scope| {
            scope.spawn(|| {
                let _joined = share.join();
                write_bytes_atomic(&c, b"from a thread").unwrap();
            });
        });
        assert!(!c.exists(), "renamed before the commit");
        set.commit().unwrap();
        assert_eq!(std::fs::read(&c).unwrap(), b"from a thread");
        std::fs::remove_file(&c).unwrap();
        // With no set open, a write is renamed at once.
        write_bytes_atomic(&a, b"at once").unwrap();
        assert_eq!(std::fs::read(&a).unwrap(), b"at once");
    }

    #[test]
    fn a_folder_is_not_a_file_to_write() {
        let dir = tempfile::tempdir().unwrap();
        let err = write_bytes_atomic(dir.path(), b"x").unwrap_err();
        assert!(err.message.contains("is a folder"), "{err}");
    }
}
