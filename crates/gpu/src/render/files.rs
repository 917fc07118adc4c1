//! The figures' PNG files, written in the order they are drawn, on a thread of their own:
//! each write syncs its file to disk (`write_bytes_atomic`), a wait that the drawing of the
//! next figure need not sit through. The thread writes into the file set of the thread that
//! starts it, if one is open (`FileSetShare`): `render --out`'s figures are then renamed
//! together, when the command is done.

use std::path::PathBuf;
use std::sync::mpsc::{channel, Sender};
use std::thread::{Scope, ScopedJoinHandle};

use deltaspace_map::{write_bytes_atomic, Error, FileSetShare};

/// The writing thread and its queue.
pub struct FileWriter<'scope> {
    queue: Sender<(PathBuf, Vec<u8>)>,
    thread: ScopedJoinHandle<'scope, Result<Vec<PathBuf>, Error>>,
}

impl<'scope> FileWriter<'scope> {
    /// Starts the thread in `scope`; it writes each queued file atomically, stopping at the
    /// first that fails.
    pub fn spawn<'env>(scope: &'scope Scope<'scope, 'env>) -> Self {
        let (queue, files) = channel::<(PathBuf, Vec<u8>)>();
        let set = FileSetShare::current();
        let thread = scope.spawn(move || {
            let _joined = set.join();
            let mut written = Vec::new();
            for (path, bytes) in files {
                write_bytes_atomic(&path, &bytes)?;
                written.push(path);
            }
            Ok(written)
        });
        FileWriter { queue, thread }
    }

    /// Queues `bytes` to be written to `path`. Once the thread has stopped at a failed
    /// write, the file is dropped: [`Self::finish`] reports that failure.
    pub fn write(&self, path: PathBuf, bytes: Vec<u8>) {
        // A closed queue means the thread stopped, and its result holds the error.
        let _ = self.queue.send((path, bytes));
    }

    /// Waits for every queued file; the paths written, in order, or the write that failed.
    pub fn finish(self) -> Result<Vec<PathBuf>, Error> {
        drop(self.queue);
        self.thread.join().unwrap_or_else(|_| {
            Err(Error::input(
                "figure",
                "the thread writing the figures stopped unexpectedly",
            ))
        })
    }
}
