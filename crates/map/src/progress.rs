//! Long work reports its progress through this trait; the CLI draws it on a terminal, and
//! everything else passes [`NoProgress`].

/// A reporter of one task at a time: `start`, any number of `set`, `finish`.
pub trait Progress: Sync {
    /// A task of `total` steps of `unit` (e.g. "layers", "designs") begins.
    fn start(&self, task: &str, unit: &str, total: u64);
    /// `done` of the task's steps are done.
    fn set(&self, done: u64);
    /// The task ended (finished or failed).
    fn finish(&self);
}

/// Reports nothing.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoProgress;

impl Progress for NoProgress {
    fn start(&self, _task: &str, _unit: &str, _total: u64) {}
    fn set(&self, _done: u64) {}
    fn finish(&self) {}
}
