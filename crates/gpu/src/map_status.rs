//! The outcome of a buffer's `map_async`, which its callback sets on whichever thread's poll
//! fires it.
//!
//! wgpu collects a finished map's callback during a poll and runs it after the poll has let
//! go of the device, on the polling thread. With one device shared by threads (the tests'
//! shared context, a renderer beside a map), another thread's poll can take the callback,
//! so this thread's `poll(Wait)` returns with the map done but its callback not yet run: the
//! readers then saw no outcome and failed with "the map callback never ran" (a render test
//! in one CI run, 2026-12-25; an earlier session's one-off failure of the rotary probe's
//! readback, whose message was not kept, may have been the same). So the reader waits for
//! the callback, bounded, after its poll.

use std::sync::{Arc, Condvar, Mutex};
use std::time::Duration;

/// How long a reader waits, after its poll, for a callback another thread is running (it
/// takes microseconds; a map that never completes fails after this).
const CALLBACK_WAIT: Duration = Duration::from_secs(10);

type Outcome = Option<Result<(), wgpu::BufferAsyncError>>;

#[derive(Clone)]
pub(crate) struct MapStatus(Arc<(Mutex<Outcome>, Condvar)>);

impl MapStatus {
    /// Requests the read map of `slice`.
    pub(crate) fn request(slice: wgpu::BufferSlice<'_>) -> Self {
        let status = MapStatus(Arc::new((Mutex::new(None), Condvar::new())));
        let slot = status.clone();
        slice.map_async(wgpu::MapMode::Read, move |result| {
            let (outcome, done) = &*slot.0;
            if let Ok(mut outcome) = outcome.lock() {
                *outcome = Some(result);
            }
            done.notify_all();
        });
        status
    }

    /// The outcome, after a poll that waited for the map's submission: at once when the
    /// callback has run, else once the thread running it has (at most [`CALLBACK_WAIT`]);
    /// None if it never does.
    pub(crate) fn take_after_poll(&self) -> Outcome {
        let (outcome, done) = &*self.0;
        let outcome = outcome.lock().ok()?;
        let (mut outcome, _) = done
            .wait_timeout_while(outcome, CALLBACK_WAIT, |outcome| outcome.is_none())
            .ok()?;
        outcome.take()
    }

    /// Whether the callback has run and reported a failure (nothing is mapped then).
    pub(crate) fn failed(&self) -> bool {
        self.0
             .0
            .lock()
            .map_or(true, |outcome| matches!(*outcome, Some(Err(_))))
    }
}
