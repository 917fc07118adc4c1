//! The adapter gate of every GPU test in the workspace, this crate's unit tests and the
//! integration tests (through tests/common/mod.rs) alike: a test without an adapter is skipped
//! visibly, named and counted, except under DELTASPACE_REQUIRE_GPU=1, where a missing adapter
//! fails it. Public only for those tests (hidden from the docs); no command uses it.
//!
//! libtest captures the print macros of a passing test, so the skip line is written to the
//! process's stderr itself; the binary's total is printed once at exit.

use std::fmt::Display;
use std::io::Write;
use std::sync::{Mutex, MutexGuard, Once, PoisonError};

/// `Ok` is the GPU; `Err` fails the calling test under DELTASPACE_REQUIRE_GPU=1, else reports
/// its skip (see [`skip`]) and gives `None`.
#[track_caller]
pub fn or_skip<T, E: Display>(opened: Result<T, E>) -> Option<T> {
    match opened {
        Ok(gpu) => Some(gpu),
        Err(err) => {
            skip(&err.to_string());
            None
        }
    }
}

/// Skips the calling GPU test for `reason`: one line on stderr naming the test (libtest names
/// each test's thread after it) and its number among this binary's skips, once per test.
#[track_caller]
pub fn skip(reason: &str) {
    if std::env::var("DELTASPACE_REQUIRE_GPU").as_deref() == Ok("1") {
        panic!("DELTASPACE_REQUIRE_GPU=1 but no GPU: {reason}");
    }
    static AT_EXIT: Once = Once::new();
    AT_EXIT.call_once(|| {
        // SAFETY: the C library's atexit, handed a plain function that never unwinds.
        unsafe { atexit(print_summary) };
    });
    let thread = std::thread::current();
    let test = thread.name().unwrap_or("<an unnamed thread>");
    if let Some(line) = SKIPS.record(test, reason) {
        let _ = std::io::stderr().lock().write_all(line.as_bytes());
    }
}

extern "C" {
    // The C library's (always linked by std); the crate has no libc dependency for it.
    fn atexit(callback: extern "C" fn()) -> std::os::raw::c_int;
}

static SKIPS: SkipLog = SkipLog::new();

extern "C" fn print_summary() {
    if let Some(line) = SKIPS.summary() {
        let _ = std::io::stderr().lock().write_all(line.as_bytes());
    }
}

/// The GPU tests one binary skipped: each test once, in order, with the first reason given.
pub struct SkipLog {
    state: Mutex<SkipState>,
}

impl Default for SkipLog {
    fn default() -> Self {
        Self::new()
    }
}

struct SkipState {
    tests: Vec<String>,
    reason: Option<String>,
}

impl SkipLog {
    pub const fn new() -> Self {
        Self {
            state: Mutex::new(SkipState {
                tests: Vec::new(),
                reason: None,
            }),
        }
    }

    fn state(&self) -> MutexGuard<'_, SkipState> {
        self.state.lock().unwrap_or_else(PoisonError::into_inner)
    }

    /// Records that `test` was skipped for `reason`: the line to print, or `None` when `test`
    /// was recorded already (a test that asks for the GPU twice is one skip).
    pub fn record(&self, test: &str, reason: &str) -> Option<String> {
        let mut state = self.state();
        if state.tests.iter().any(|seen| seen == test) {
            return None;
        }
        state.tests.push(test.to_string());
        state.reason.get_or_insert_with(|| reason.to_string());
        Some(format!(
            "deltaspace: skipped GPU test {} of this binary: {test} ({reason})\n",
            state.tests.len()
        ))
    }

    /// How many tests were skipped.
    pub fn count(&self) -> usize {
        self.state().tests.len()
    }

    /// The line printed at exit, or `None` when no test was skipped.
    pub fn summary(&self) -> Option<String> {
        let state = self.state();
        let reason = state.reason.as_deref()?;
        let count = state.tests.len();
        let tests = if count == 1 { "test" } else { "tests" };
        Some(format!(
            "deltaspace: {count} GPU {tests} of this binary did not run: {reason}\n"
        ))
    }
}

#[test]
fn skipped_gpu_tests_are_named_counted_and_summed_up() {
    let log = SkipLog::new();
    assert_eq!(log.summary(), None);
    assert_eq!(
        log.record("render::tests::a", "no GPU adapter (adapters found: none)")
            .as_deref(),
        Some(
            "deltaspace: skipped GPU test 1 of this binary: render::tests::a \
             (no GPU adapter (adapters found: none))\n"
        )
    );
    assert_eq!(
        log.record("render::tests::a", "again"),
        None,
        "one skip per test"
    );
    let second = log.record("render::tests::b", "device lost").unwrap();
    assert!(
        second.contains("GPU test 2 of this binary: render::tests::b (device lost)"),
        "{second}"
    );
    assert_eq!(log.count(), 2);
    assert_eq!(
        log.summary().as_deref(),
        Some(
            "deltaspace: 2 GPU tests of this binary did not run: \
             no GPU adapter (adapters found: none)\n"
        )
    );
    let one = SkipLog::new();
    one.record("only", "why");
    assert_eq!(
        one.summary().as_deref(),
        Some("deltaspace: 1 GPU test of this binary did not run: why\n")
    );
}
