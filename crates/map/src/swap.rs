//! Output folders as a whole: the map folder is replaced as one set, a marker says which
//! folders deltaspace may replace, and a lock keeps two runs from writing one folder.
//!
//! **Replacing a map folder.** `deltaspace map --out DIR` builds the new folder beside DIR
//! (`.deltaspace-<pid>-map-<n>.partial`, in DIR's parent), writes every file and figure into
//! it, carries over what the map does not own, and then swaps the two folders in one step
//! (Linux `renameat2(RENAME_EXCHANGE)`); the old folder is removed afterwards. A reader of
//! DIR sees the old map or the new one, never a mix. Where the exchange is not supported
//! (another OS, or a file system without it) DIR is renamed aside and the new folder renamed
//! in: for the moment between the two renames DIR does not exist, but it never holds a mix.
//! - Only a folder that is absent, empty or marked as deltaspace's own (the [`MARKER`] file
//!   `.deltaspace`) is replaced; anything else is refused, so that `--out .` never swaps
//!   away a user's files.
//! - A symlinked DIR is followed: its target is swapped and the link stays.
//! - Entries the map does not own (`traj/`, `jointmap/`, `pose.png` and anything else that
//!   is not one of its files, [`crate::folder::owns`]) are carried into the new folder as
//!   hard links (copies where a file system has none), so that a kill at any moment leaves
//!   them in the old folder or in both.
//! - A run killed at any point leaves DIR whole and its temporaries beside it, named with
//!   its pid; the next run writing there removes those of dead writers
//!   ([`crate::remove_stale_partials`]).
//! - A run that fails before it writes anything removes the folders it created.
//!
//! **Markers.** `map` writes the marker into every folder it builds. `traj`, `jointmap`,
//! `pose` and `render --out` write it into the folder they lock (below) when they create
//! it, so that a later `map` into it replaces it, carrying their files over. A folder that
//! existed before is never marked by them.
//!
//! **Locks.** A lock is a non-blocking `flock` on the folder itself; a command that finds it
//! taken fails with "another deltaspace run is writing DIR". Each command locks the folder
//! a map would swap, the one its output sits in:
//! - `map`: its `--out` folder, exclusively, from before the computation to the swap;
//! - `traj` and `jointmap`: the folder their `--out` folder sits in (the robot folder,
//!   `deltaspace-out/<robot>` by default), shared;
//! - `pose`: the folder its PNG sits in, shared;
//! - `render DIR`: DIR, exclusively when the figures go into it, else shared, and its
//!   `--out` folder exclusively.
//!
//! Shared locks do not exclude each other: a `traj` and a `jointmap` of one robot run side
//! by side, and neither runs while that robot's map is being replaced. Where the file system
//! has no locks (some network file systems) the runs go on unlocked.

use std::fs::File;
use std::io;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU32, Ordering};

use crate::folder::owns;
use crate::output::{follow_dangling, is_temporary, parent_of, temp_prefix, FileSet};
use crate::{remove_stale_partials, write_bytes_atomic, Error};

/// The file that marks a folder as deltaspace's own: a map run may replace it.
pub const MARKER: &str = ".deltaspace";

const MARKER_TEXT: &str = "This folder was written by deltaspace. `deltaspace map --out` \
replaces it as a whole: its own files (summary.json, layers.csv, robot.toml, the .npy and \
.vti arrays, the figures) are rewritten, everything else (traj/, jointmap/, pose.png, ...) \
is kept.\n";

/// How a folder is locked: shared by runs that write inside it, exclusive for one that
/// replaces it or rewrites its files.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LockMode {
    Shared,
    Exclusive,
}

/// A held folder lock; dropping it releases the lock.
#[derive(Debug)]
pub struct FolderLock {
    _file: Option<File>,
}

/// Locks the folder `dir` without waiting; `shown` is how messages name it.
pub fn lock_folder(dir: &Path, shown: &Path, mode: LockMode) -> Result<FolderLock, Error> {
    let busy = || Error::Busy {
        dir: shown.display().to_string(),
    };
    // A folder replaced between opening and locking it is not the one at `dir` any more:
    // lock the new one (a map swapping `dir` leaves a new folder there, once).
    for _ in 0..16 {
        let file = File::open(dir).map_err(|err| Error::io(shown.display(), err))?;
        match flock(&file, mode) {
            Ok(true) => {}
            Ok(false) => return Err(busy()),
            // No locks on this file system: go on unlocked.
            Err(_) => return Ok(FolderLock { _file: None }),
        }
        if same_file(&file, dir) {
            return Ok(FolderLock { _file: Some(file) });
        }
    }
    Err(busy())
}

/// `Ok(false)`: another holder has it.
#[cfg(unix)]
fn flock(file: &File, mode: LockMode) -> io::Result<bool> {
    use std::os::unix::io::AsRawFd;
    let operation = match mode {
        LockMode::Shared => libc::LOCK_SH,
        LockMode::Exclusive => libc::LOCK_EX,
    } | libc::LOCK_NB;
    loop {
        // SAFETY: a valid open descriptor, borrowed for the call.
        if unsafe { libc::flock(file.as_raw_fd(), operation) } == 0 {
            return Ok(true);
        }
        let err = io::Error::last_os_error();
        match err.raw_os_error() {
            Some(libc::EINTR) => continue,
            Some(code) if code == libc::EWOULDBLOCK => return Ok(false),
            _ => return Err(err),
        }
    }
}

#[cfg(not(unix))]
fn flock(_file: &File, _mode: LockMode) -> io::Result<bool> {
    Err(io::Error::other("no folder locks on this platform"))
}

#[cfg(unix)]
fn same_file(file: &File, path: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (file.metadata(), std::fs::metadata(path)) {
        (Ok(held), Ok(now)) => held.dev() == now.dev() && held.ino() == now.ino(),
        _ => false,
    }
}

#[cfg(not(unix))]
fn same_file(_file: &File, _path: &Path) -> bool {
    true
}

/// Folders created by a run, removed again (when still empty, or holding only the marker)
/// unless the run [`keep`](NewDirs::keep)s them.
#[derive(Debug, Default)]
struct NewDirs {
    created: Vec<PathBuf>,
    keep: bool,
}

impl NewDirs {
    /// Creates `dir` and its missing parents.
    fn create(dir: &Path) -> Result<NewDirs, Error> {
        let mut missing = Vec::new();
        let mut current = dir;
        while std::fs::metadata(current).is_err_and(|err| err.kind() == io::ErrorKind::NotFound) {
            missing.push(current.to_path_buf());
            match current.parent() {
                Some(parent) if !parent.as_os_str().is_empty() => current = parent,
                _ => break,
            }
        }
        let mut dirs = NewDirs::default();
        for dir in missing.into_iter().rev() {
            match std::fs::create_dir(&dir) {
                Ok(()) => dirs.created.push(dir),
                Err(err) if err.kind() == io::ErrorKind::AlreadyExists => {}
                Err(err) => return Err(Error::io(dir.display(), err)),
            }
        }
        Ok(dirs)
    }

    fn made(&self, dir: &Path) -> bool {
        self.created.iter().any(|made| made == dir)
    }

    fn keep(&mut self) {
        self.keep = true;
    }
}

impl Drop for NewDirs {
    fn drop(&mut self) {
        if self.keep {
            return;
        }
        for dir in self.created.iter().rev() {
            let only_marker = std::fs::read_dir(dir).is_ok_and(|entries| {
                let names: Vec<_> = entries.flatten().map(|e| e.file_name()).collect();
                names.len() == 1 && names[0] == MARKER
            });
            if only_marker {
                let _ = std::fs::remove_file(dir.join(MARKER));
            }
            let _ = std::fs::remove_dir(dir);
        }
    }
}

/// Whether `dir` holds nothing but deltaspace temporaries.
fn is_empty(dir: &Path) -> io::Result<bool> {
    for entry in std::fs::read_dir(dir)? {
        let name = entry?.file_name();
        if !is_temporary(&name.to_string_lossy()) {
            return Ok(false);
        }
    }
    Ok(true)
}

fn is_marked(dir: &Path) -> bool {
    std::fs::symlink_metadata(dir.join(MARKER)).is_ok_and(|meta| meta.is_file())
}

/// A folder a command writes inside of, in the folder `holder` that a map may replace:
/// created with its parents, `holder` locked (see the module's rules) and marked when this
/// run created it. The files the command writes on this thread until
/// [`finish`](InsideFolder::finish) are one [`FileSet`]: finish renames them all into place,
/// and a run that fails on the way replaces none of them (the figures' writer thread joins
/// the set). Dropped without finish, it also removes the folders it created.
#[derive(Debug)]
pub struct InsideFolder {
    // Dropped first: an unfinished run's temporaries go before its folders.
    files: Option<FileSet>,
    dirs: NewDirs,
    holder_dirs: NewDirs,
    _lock: FolderLock,
}

impl InsideFolder {
    /// Prepares `dir`, which sits in (or is) `holder`, locking `holder` as `mode`.
    pub fn open(dir: &Path, holder: &Path, mode: LockMode) -> Result<InsideFolder, Error> {
        for folder in [holder, dir] {
            if std::fs::metadata(folder).is_ok_and(|meta| !meta.is_dir()) {
                return Err(Error::input(
                    "out",
                    format!("{} exists and is not a folder", folder.display()),
                ));
            }
        }
        let holder_dirs = NewDirs::create(holder)?;
        let lock = lock_folder(holder, holder, mode)?;
        if holder_dirs.made(holder) {
            write_bytes_atomic(&holder.join(MARKER), MARKER_TEXT.as_bytes())?;
        }
        let dirs = NewDirs::create(dir)?;
        Ok(InsideFolder {
            files: Some(FileSet::open()),
            dirs,
            holder_dirs,
            _lock: lock,
        })
    }

    /// The outputs are written: rename them into place, keep the folders, release the lock.
    pub fn finish(mut self) -> Result<(), Error> {
        if let Some(files) = self.files.take() {
            files.commit()?;
        }
        self.dirs.keep();
        self.holder_dirs.keep();
        Ok(())
    }
}

/// A map's output folder, locked from before the computation until the new folder
/// replaces it ([`MapFolder::replace`]).
#[derive(Debug)]
pub struct MapFolder {
    // Dropped in this order: a failed run removes the folders it created under its lock.
    dirs: NewDirs,
    _lock: FolderLock,
    /// The folder swapped: `shown` with its symlinks followed.
    target: PathBuf,
    shown: PathBuf,
}

/// The new map folder, built beside the old one; removed when dropped unless it replaced it.
#[derive(Debug)]
pub struct Staging {
    path: PathBuf,
}

impl Staging {
    pub fn path(&self) -> &Path {
        &self.path
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.path);
    }
}

impl MapFolder {
    /// Checks that `out` may be replaced (absent, empty or marked), creates it if absent
    /// (with its parents: removed again if the run fails), locks it and removes the
    /// temporaries killed runs left beside it.
    pub fn open(out: &Path) -> Result<MapFolder, Error> {
        let target = resolve(out)?;
        // Swapping the current folder (or one above it) would leave this shell in the
        // removed old one.
        if let Ok(cwd) = std::env::current_dir().and_then(std::fs::canonicalize) {
            if cwd.starts_with(&target) {
                return Err(Error::input(
                    out.display(),
                    "is the current folder or holds it: a map folder is replaced as a whole, \
                     which would leave your shell in the removed old folder; choose a \
                     subfolder (e.g. --out map)",
                ));
            }
        }
        check_replaceable(&target, out)?;
        let dirs = NewDirs::create(&target)?;
        let lock = lock_folder(&target, out, LockMode::Exclusive)?;
        // Under the lock, again: another run may have written there in between.
        check_replaceable(&target, out)?;
        remove_stale_partials(parent_of(&target));
        Ok(MapFolder {
            dirs,
            _lock: lock,
            target,
            shown: out.to_path_buf(),
        })
    }

    /// A new, empty folder beside the one to replace, for the new map's files.
    pub fn stage(&self) -> Result<Staging, Error> {
        let path = temp_beside(&self.target, "map")?;
        let staging = Staging { path };
        if let Ok(meta) = std::fs::metadata(&self.target) {
            let _ = std::fs::set_permissions(&staging.path, meta.permissions());
        }
        Ok(staging)
    }

    /// Marks `staging`, carries over what the map does not own and swaps it with the old
    /// folder, which is then removed.
    pub fn replace(mut self, staging: Staging) -> Result<(), Error> {
        let shown = self.shown.display().to_string();
        write_bytes_atomic(&staging.path.join(MARKER), MARKER_TEXT.as_bytes())?;
        carry(&self.target, &staging.path).map_err(|err| Error::io(&shown, err))?;
        sync_dir(&staging.path);
        let old = swap(&self.target, staging).map_err(|err| Error::io(&shown, err))?;
        drop(old);
        sync_dir(parent_of(&self.target));
        self.dirs.keep();
        Ok(())
    }
}

/// The folder `out` names, its symlinks followed (absolute when it exists).
fn resolve(out: &Path) -> Result<PathBuf, Error> {
    let shown = out.display();
    let target = match std::fs::metadata(out) {
        Ok(meta) if meta.is_dir() => {
            std::fs::canonicalize(out).map_err(|err| Error::io(&shown, err))?
        }
        Ok(_) => return Err(Error::input(&shown, "not a folder")),
        Err(err) if err.kind() == io::ErrorKind::NotFound => {
            follow_dangling(out).map_err(|err| Error::io(&shown, err))?
        }
        Err(err) => return Err(Error::io(&shown, err)),
    };
    match target.file_name() {
        Some(_) => Ok(target),
        None => Err(Error::input(
            &shown,
            "cannot be replaced: it names no folder of its own (use a path that ends in a \
             folder's name)",
        )),
    }
}

/// Refuses a folder that is neither absent, empty nor marked.
fn check_replaceable(target: &Path, shown: &Path) -> Result<(), Error> {
    match is_empty(target) {
        Err(err) if err.kind() == io::ErrorKind::NotFound => Ok(()),
        Err(err) => Err(Error::io(shown.display(), err)),
        Ok(true) => Ok(()),
        Ok(false) if is_marked(target) => Ok(()),
        Ok(false) => Err(Error::input(
            shown.display(),
            format!(
                "not empty, and not a folder deltaspace wrote (it has no {MARKER} marker): \
                 refusing to replace it; choose a new or empty --out folder"
            ),
        )),
    }
}

/// A free name beside `target` for a temporary of this process.
fn temp_path(target: &Path, tag: &str) -> PathBuf {
    static COUNTER: AtomicU32 = AtomicU32::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    parent_of(target).join(format!("{}{tag}-{n}.partial", temp_prefix()))
}

/// A new folder beside `target`, named as a temporary of this process.
fn temp_beside(target: &Path, tag: &str) -> Result<PathBuf, Error> {
    loop {
        let path = temp_path(target, tag);
        match std::fs::create_dir(&path) {
            Ok(()) => return Ok(path),
            Err(err) if err.kind() == io::ErrorKind::AlreadyExists => continue,
            Err(err) => return Err(Error::io(path.display(), err)),
        }
    }
}

/// Links every entry of `old` the map does not own into `new`.
fn carry(old: &Path, new: &Path) -> io::Result<()> {
    for entry in std::fs::read_dir(old)? {
        let entry = entry?;
        let name = entry.file_name();
        let text = name.to_string_lossy();
        if text == MARKER || is_temporary(&text) || owns(&text) {
            continue;
        }
        link_tree(&entry.path(), &new.join(&name))?;
    }
    Ok(())
}

/// `src` again at `dst`: folders recreated, files hard-linked (copied where links fail),
/// symlinks recreated as they are; temporaries left out.
fn link_tree(src: &Path, dst: &Path) -> io::Result<()> {
    let meta = std::fs::symlink_metadata(src)?;
    let kind = meta.file_type();
    if kind.is_symlink() {
        let link = std::fs::read_link(src)?;
        #[cfg(unix)]
        return std::os::unix::fs::symlink(link, dst);
        #[cfg(not(unix))]
        return std::fs::copy(src, dst).map(|_| ());
    }
    if kind.is_dir() {
        std::fs::create_dir(dst)?;
        for entry in std::fs::read_dir(src)? {
            let entry = entry?;
            if !is_temporary(&entry.file_name().to_string_lossy()) {
                link_tree(&entry.path(), &dst.join(entry.file_name()))?;
            }
        }
        return std::fs::set_permissions(dst, meta.permissions());
    }
    match std::fs::hard_link(src, dst) {
        Ok(()) => Ok(()),
        Err(_) if kind.is_file() => std::fs::copy(src, dst).map(|_| ()),
        Err(err) => Err(err),
    }
}

/// Puts `staging` at `target`; returns the old folder (now under a temporary's name).
fn swap(target: &Path, mut staging: Staging) -> io::Result<Staging> {
    if exchange(&staging.path, target)? {
        return Ok(staging);
    }
    // No exchange here: the old folder goes aside, the new one in.
    let aside = temp_path(target, "old");
    std::fs::rename(target, &aside)?;
    if let Err(err) = std::fs::rename(&staging.path, target) {
        let _ = std::fs::rename(&aside, target);
        return Err(err);
    }
    staging.path = aside;
    Ok(staging)
}

/// Exchanges two folders in one step; `Ok(false)` where the system cannot.
#[cfg(all(target_os = "linux", any(target_env = "gnu", target_env = "musl")))]
fn exchange(a: &Path, b: &Path) -> io::Result<bool> {
    use std::ffi::CString;
    use std::os::unix::ffi::OsStrExt;
    let path = |p: &Path| {
        CString::new(p.as_os_str().as_bytes())
            .map_err(|_| io::Error::new(io::ErrorKind::InvalidInput, "a NUL byte in a path"))
    };
    let (a, b) = (path(a)?, path(b)?);
    // SAFETY: two NUL-terminated paths that live across the call.
    let done = unsafe {
        libc::renameat2(
            libc::AT_FDCWD,
            a.as_ptr(),
            libc::AT_FDCWD,
            b.as_ptr(),
            libc::RENAME_EXCHANGE,
        )
    };
    if done == 0 {
        return Ok(true);
    }
    let err = io::Error::last_os_error();
    match err.raw_os_error() {
        Some(libc::EINVAL | libc::ENOSYS | libc::EOPNOTSUPP) => Ok(false),
        _ => Err(err),
    }
}

#[cfg(not(all(target_os = "linux", any(target_env = "gnu", target_env = "musl"))))]
fn exchange(_a: &Path, _b: &Path) -> io::Result<bool> {
    Ok(false)
}

/// Flushes a folder's entries to disk, where the system allows.
fn sync_dir(dir: &Path) {
    if let Ok(file) = File::open(dir) {
        let _ = file.sync_all();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_failed_run_removes_the_folders_it_made() {
        let temp = tempfile::tempdir().unwrap();
        let out = temp.path().join("a/b/c");
        {
            let _folder = MapFolder::open(&out).unwrap();
            assert!(out.is_dir());
        }
        assert!(!temp.path().join("a").exists());
        {
            let _inside = InsideFolder::open(&out, parent_of(&out), LockMode::Shared).unwrap();
            assert!(temp.path().join("a/b").join(MARKER).is_file());
        }
        assert!(!temp.path().join("a").exists());
    }

    #[test]
    fn locks_exclude_as_their_mode_says() {
        let temp = tempfile::tempdir().unwrap();
        let dir = temp.path();
        let shared = lock_folder(dir, dir, LockMode::Shared).unwrap();
        let again = lock_folder(dir, dir, LockMode::Shared).unwrap();
        let err = lock_folder(dir, dir, LockMode::Exclusive).unwrap_err();
        assert_eq!(
            err.to_string(),
            format!("another deltaspace run is writing {}", dir.display())
        );
        drop((shared, again));
        let _only = lock_folder(dir, dir, LockMode::Exclusive).unwrap();
        assert!(lock_folder(dir, dir, LockMode::Shared).is_err());
    }

    #[test]
    fn a_swap_keeps_the_foreign_entries_and_drops_the_maps_own() {
        let temp = tempfile::tempdir().unwrap();
        let out = temp.path().join("robot");
        std::fs::create_dir_all(out.join("traj/deep")).unwrap();
        std::fs::write(out.join(MARKER), "").unwrap();
        std::fs::write(out.join("traj/deep/report.json"), "{}").unwrap();
        std::fs::write(out.join("pose.png"), "png").unwrap();
        std::fs::write(out.join("lci.npy"), "old").unwrap();
        std::fs::write(out.join("view3d.png"), "old").unwrap();
        let folder = MapFolder::open(&out).unwrap();
        let staging = folder.stage().unwrap();
        std::fs::write(staging.path().join("summary.json"), "{}").unwrap();
        folder.replace(staging).unwrap();
        let mut names: Vec<String> = std::fs::read_dir(&out)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        assert_eq!(names, [MARKER, "pose.png", "summary.json", "traj"]);
        assert_eq!(
            std::fs::read_to_string(out.join("traj/deep/report.json")).unwrap(),
            "{}"
        );
        // Nothing is left beside it.
        let beside: Vec<_> = std::fs::read_dir(temp.path()).unwrap().collect();
        assert_eq!(beside.len(), 1);
    }
}
