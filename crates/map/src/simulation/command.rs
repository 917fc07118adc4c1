//! What the controller is asked to follow: the platform's commanded motion as a function of
//! time. A planned trajectory ([`PlanCommand`]) holds its last point at rest after it ends;
//! tests give their own (a step, a free fall).

use glam::DVec3;

use deltaspace_model::Model;

use crate::trajectory::sample::sample_at;
use crate::trajectory::Plan;

/// The commanded platform motion at one instant (mm, mm/s, mm/s²).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Commanded {
    pub p: DVec3,
    pub v: DVec3,
    pub a: DVec3,
    /// The plan's segment (0-based), or the segment count while it settles after the end.
    pub segment: usize,
}

/// A commanded motion, defined for every t ≥ 0.
pub trait Command: Sync {
    /// The motion at `t`, or why there is none (a joint move whose pose has no FK point).
    fn at(&self, t: f64) -> Result<Commanded, String>;
    /// How long the commanded motion moves, s (the run adds its settling time).
    fn duration(&self) -> f64;
    /// The number of segments (the settling phase is segment `segments()`).
    fn segments(&self) -> usize;
}

/// A planned trajectory as a command: exactly `traj`'s samples, the end held at rest.
pub struct PlanCommand<'a> {
    pub model: &'a Model,
    pub plan: &'a Plan,
}

impl Command for PlanCommand<'_> {
    fn at(&self, t: f64) -> Result<Commanded, String> {
        let settling = t > self.plan.duration;
        let sample = sample_at(self.model, self.plan, t.min(self.plan.duration));
        let (Some(p), Some(v), Some(a)) = (sample.p, sample.v, sample.a) else {
            return Err(format!(
                "the plan has no platform pose at t = {t:.6} s (segment {}): `deltaspace \
                 traj` shows where it leaves the workspace",
                sample.segment + 1
            ));
        };
        Ok(if settling {
            Commanded {
                p,
                v: DVec3::ZERO,
                a: DVec3::ZERO,
                segment: self.segments(),
            }
        } else {
            Commanded {
                p,
                v,
                a,
                segment: sample.segment,
            }
        })
    }

    fn duration(&self) -> f64 {
        self.plan.duration
    }

    fn segments(&self) -> usize {
        self.plan.segments.len()
    }
}
