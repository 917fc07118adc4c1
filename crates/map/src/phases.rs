//! The phases of a run and how long each took: `summary.json`'s `run.phases`, the `main` row
//! of `deltaspace bench`, and the end of `map`'s report.

use std::time::Instant;

use serde::{Deserialize, Serialize};

/// One phase of a run and its wall time.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PhaseTime {
    pub name: String,
    pub seconds: f64,
}

/// Times consecutive phases: each [`PhaseClock::mark`] closes the phase that began at the
/// previous mark (or at the clock's start).
#[derive(Debug, Clone)]
pub struct PhaseClock {
    started: Instant,
    last: Instant,
    phases: Vec<PhaseTime>,
}

impl Default for PhaseClock {
    fn default() -> Self {
        Self::start()
    }
}

impl PhaseClock {
    pub fn start() -> Self {
        let now = Instant::now();
        PhaseClock {
            started: now,
            last: now,
            phases: Vec::new(),
        }
    }

    /// Closes the phase `name`, begun at the previous mark.
    pub fn mark(&mut self, name: &str) {
        let now = Instant::now();
        self.push(name, (now - self.last).as_secs_f64());
        self.last = now;
    }

    /// Closes a phase that holds a part timed on its own: `part` gets `part_seconds` of it
    /// and `name` the rest (e.g. the evaluation and, within it, the readback).
    pub fn mark_with_part(&mut self, name: &str, part: &str, part_seconds: f64) {
        self.mark_with_parts(name, &[(part, part_seconds)]);
    }

    /// [`PhaseClock::mark_with_part`] with several parts, each given at most what the phase
    /// has left after those before it.
    pub fn mark_with_parts(&mut self, name: &str, parts: &[(&str, f64)]) {
        let now = Instant::now();
        let mut rest = (now - self.last).as_secs_f64();
        let parts: Vec<(&str, f64)> = parts
            .iter()
            .map(|&(part, seconds)| {
                let seconds = seconds.clamp(0.0, rest);
                rest -= seconds;
                (part, seconds)
            })
            .collect();
        self.push(name, rest);
        for (part, seconds) in parts {
            self.push(part, seconds);
        }
        self.last = now;
    }

    /// Closes a phase made of `parts` timed on their own (a callee's phases): they are
    /// recorded as they are, and what the phase took beyond them as `rest`.
    pub fn mark_parts(&mut self, parts: &[PhaseTime], rest: &str) {
        let now = Instant::now();
        let whole = (now - self.last).as_secs_f64();
        let timed: f64 = parts.iter().map(|part| part.seconds).sum();
        self.phases.extend_from_slice(parts);
        self.push(rest, (whole - timed).max(0.0));
        self.last = now;
    }

    /// Records a phase measured elsewhere (a part of the phase being timed), as it is.
    pub fn push(&mut self, name: &str, seconds: f64) {
        self.phases.push(PhaseTime {
            name: name.to_string(),
            seconds,
        });
    }

    /// Seconds since the clock started.
    pub fn total_seconds(&self) -> f64 {
        self.started.elapsed().as_secs_f64()
    }

    pub fn phases(&self) -> &[PhaseTime] {
        &self.phases
    }
}
