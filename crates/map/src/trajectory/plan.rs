//! Segments, their synchronised profiles, the timeline, and blends.
//!
//! Timeline. Without a blend a segment ends at rest: motion, then its `dwell`. The seed
//! planner also keeps the seed's own chaining: each `trajectory_gen` ends at
//! `end_time = T + 0.01` (10 ms at rest), and the script starts a second moveJ a further
//! 0.01 s later (`joint_times1(1,5) + 0.01`); a second moveL starts at `end_time` (its
//! `+ 0.00001`, like the 1e-5 s breakpoint nudges inside `trajectory_gen`, only kept the
//! Simulink lookup table's breakpoints distinct, and is dropped).
//!
//! Blends. Segments joined by `blend` form a chain planned in one space, and the chain's
//! motion is the superposition of its segments' motions: segment k+1 starts when segment k
//! begins to decelerate. All segments of a chain share one ramp (the longest any of them
//! needs), so each overlap is a single monotone change from one cruise velocity to the next:
//! speed stays within both segments' limits, and on an axis that keeps its direction the
//! acceleration (and jerk) stays within them too. On an axis that reverses at the via the
//! two ramps add, so those segments are planned with half the acceleration and jerk on that
//! axis. The path cuts the corner: it passes near the via point, not through it.

use glam::DVec3;

use super::profile::{seed_sync, time_optimal, with_ramp, AxisLimits, SeedSync, SyncProfile};
use super::spec::{Mode, Planner, SegmentSpec, Waypoints};
use super::TrajectoryError;
use deltaspace_model::{ik, Joints, Model};

/// The seed's `end_time = max_total_time + 0.01`: time at rest after each of its moves, s.
pub const SEED_END_HOLD_S: f64 = 0.01;
/// The seed's extra `+ 0.01` before its second moveJ, s.
pub const SEED_JOINT_GAP_S: f64 = 0.01;

/// One planned segment, `points[k]` → `points[k+1]`.
#[derive(Debug, Clone, PartialEq)]
pub struct PlannedSegment {
    /// 1-based, as the report numbers them.
    pub number: usize,
    pub mode: Mode,
    /// Task-space targets (offset applied), mm.
    pub from: DVec3,
    pub to: DVec3,
    /// IK of the targets; always present for joint moves.
    pub from_q: Option<Joints>,
    pub to_q: Option<Joints>,
    /// Displacement in the planned space: mm, or mm of carriage travel.
    pub displacement: [f64; 3],
    /// The file's limits for this segment (what validation checks).
    pub spec: SegmentSpec,
    /// The limits the profile was built with (lower inside blends, see the module doc).
    pub planned_limits: AxisLimits,
    pub profile: SyncProfile,
    /// The seed's per-axis breakdown, for planner = "seed".
    pub seed: Option<SeedSync>,
    /// When the segment starts, s.
    pub t_start: f64,
    /// Time until the next segment starts (or the trajectory ends), s: motion, holds, dwell;
    /// shorter than the motion when blending into the next.
    pub duration: f64,
    pub blend_into_next: bool,
    /// Index of the chain (run of blended segments) it belongs to.
    pub chain: usize,
}

impl PlannedSegment {
    /// The synchronised cruise velocity per axis, d_i/(T − Ta) (signed).
    pub fn v_cruise(&self) -> [f64; 3] {
        let rate = self.profile.cruise_rate();
        self.displacement.map(|d| d * rate)
    }

    /// The synchronised ramp acceleration per axis, v_i/(Ta − Tj) (signed).
    pub fn a_accel(&self) -> [f64; 3] {
        let peak = self.profile.peak_acceleration();
        self.displacement.map(|d| d * peak)
    }

    /// The start in the planned space.
    pub fn start_coords(&self) -> [f64; 3] {
        match self.mode {
            Mode::Linear => self.from.to_array(),
            Mode::Joint => self.from_q.expect("joint moves have joint values"),
        }
    }
}

/// A run of segments joined by blends, all in one space.
#[derive(Debug, Clone, PartialEq)]
pub struct Chain {
    pub mode: Mode,
    /// First and last segment index (inclusive).
    pub first: usize,
    pub last: usize,
    /// Where the chain starts in its space.
    pub start: [f64; 3],
    pub t_start: f64,
    /// When the next chain starts, or the trajectory ends.
    pub t_end: f64,
}

/// The whole trajectory.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    pub planner: Planner,
    pub segments: Vec<PlannedSegment>,
    pub chains: Vec<Chain>,
    /// End of the last segment including its holds, s.
    pub duration: f64,
}

/// Position and derivatives in the planned space of the chain active at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanState {
    pub chain: usize,
    /// The latest segment that has started (index).
    pub segment: usize,
    pub mode: Mode,
    pub position: [f64; 3],
    pub velocity: [f64; 3],
    pub acceleration: [f64; 3],
    pub jerk: [f64; 3],
}

impl Plan {
    /// The commanded state at time `t` (clamped to [0, duration]).
    pub fn state_at(&self, t: f64) -> PlanState {
        let t = t.clamp(0.0, self.duration);
        let chain_index = self
            .chains
            .partition_point(|chain| chain.t_start <= t)
            .saturating_sub(1);
        let chain = &self.chains[chain_index];
        let mut state = PlanState {
            chain: chain_index,
            segment: chain.first,
            mode: chain.mode,
            position: chain.start,
            velocity: [0.0; 3],
            acceleration: [0.0; 3],
            jerk: [0.0; 3],
        };
        for index in chain.first..=chain.last {
            let segment = &self.segments[index];
            if segment.t_start <= t {
                state.segment = index;
            }
            let shape = segment.profile.eval(t - segment.t_start);
            for axis in 0..3 {
                let [p, v, a, j] = shape.scaled(segment.displacement[axis]);
                state.position[axis] += p;
                state.velocity[axis] += v;
                state.acceleration[axis] += a;
                state.jerk[axis] += j;
            }
        }
        state
    }
}

/// Plans every segment of `waypoints` for `model`.
pub fn plan(model: &Model, waypoints: &Waypoints) -> Result<Plan, TrajectoryError> {
    let targets = waypoints.targets();
    let joints: Vec<Option<Joints>> = targets.iter().map(|p| ik(model, *p).ok()).collect();
    let count = waypoints.segments.len();

    let mut segments = Vec::with_capacity(count);
    for (index, spec) in waypoints.segments.iter().enumerate() {
        let (from, to) = (targets[index], targets[index + 1]);
        let displacement = match spec.mode {
            Mode::Linear => (to - from).to_array(),
            Mode::Joint => {
                let end_joints = |point: usize| {
                    joints[point].ok_or_else(|| TrajectoryError::WaypointUnreachable {
                        index: point,
                        point: targets[point].to_array(),
                        error: ik(model, targets[point]).expect_err("no joints means IK failed"),
                    })
                };
                let (start, end) = (end_joints(index)?, end_joints(index + 1)?);
                std::array::from_fn(|i| end[i] - start[i])
            }
        };
        let limits = AxisLimits {
            v_max: spec.v_max,
            a_max: spec.a_max,
            j_max: match waypoints.planner {
                Planner::SCurve => spec.j_max,
                Planner::Seed | Planner::Trapezoid => None,
            },
        };
        segments.push(PlannedSegment {
            number: index + 1,
            mode: spec.mode,
            from,
            to,
            from_q: joints[index],
            to_q: joints[index + 1],
            displacement,
            spec: spec.clone(),
            planned_limits: limits,
            profile: SyncProfile::STILL,
            seed: None,
            t_start: 0.0,
            duration: 0.0,
            blend_into_next: false,
            chain: 0,
        });
    }

    // A zero-length segment ends every blend: there is no direction to carry on in.
    let moves = |segment: &PlannedSegment| segment.displacement.iter().any(|d| *d != 0.0);
    for index in 0..count.saturating_sub(1) {
        segments[index].blend_into_next = waypoints.segments[index].blend
            && moves(&segments[index])
            && moves(&segments[index + 1]);
    }

    let mut chains = Vec::new();
    let mut first = 0;
    for index in 0..count {
        if index + 1 < count && segments[index].blend_into_next {
            continue;
        }
        plan_chain(&mut segments[first..=index], waypoints.planner)?;
        chains.push(Chain {
            mode: segments[first].mode,
            first,
            last: index,
            start: segments[first].start_coords(),
            t_start: 0.0,
            t_end: 0.0,
        });
        for segment in &mut segments[first..=index] {
            segment.chain = chains.len() - 1;
        }
        first = index + 1;
    }

    let duration = lay_out_timeline(&mut segments, &mut chains, waypoints.planner);
    Ok(Plan {
        planner: waypoints.planner,
        segments,
        chains,
        duration,
    })
}

/// Profiles for one chain (a single segment when nothing blends).
fn plan_chain(chain: &mut [PlannedSegment], planner: Planner) -> Result<(), TrajectoryError> {
    if let [segment] = chain {
        match planner {
            Planner::Seed => {
                let seed = seed_sync(segment.displacement, segment.spec.v_max, segment.spec.a_max)
                    .ok_or(TrajectoryError::SeedZeroLength {
                        segment: segment.number,
                    })?;
                segment.profile = seed.profile();
                segment.seed = Some(seed);
            }
            Planner::Trapezoid | Planner::SCurve => {
                segment.profile = time_optimal(segment.displacement, &segment.planned_limits);
            }
        }
        return Ok(());
    }
    let own_limits: Vec<AxisLimits> = chain.iter().map(|s| s.planned_limits).collect();
    for index in 0..chain.len() {
        let mut limits = own_limits[index];
        let neighbours = [
            index.checked_sub(1),
            Some(index + 1).filter(|n| *n < chain.len()),
        ];
        for neighbour in neighbours.into_iter().flatten() {
            let other = own_limits[neighbour];
            for axis in 0..3 {
                limits.v_max[axis] = limits.v_max[axis].min(other.v_max[axis]);
                limits.a_max[axis] = limits.a_max[axis].min(other.a_max[axis]);
                if let (Some(own), Some(other)) = (limits.j_max.as_mut(), other.j_max) {
                    own[axis] = own[axis].min(other[axis]);
                }
                let reverses =
                    chain[index].displacement[axis] * chain[neighbour].displacement[axis] < 0.0;
                if reverses {
                    limits.a_max[axis] *= 0.5;
                    if let Some(jerk) = limits.j_max.as_mut() {
                        jerk[axis] *= 0.5;
                    }
                }
            }
        }
        chain[index].planned_limits = limits;
    }
    let alone: Vec<SyncProfile> = chain
        .iter()
        .map(|s| time_optimal(s.displacement, &s.planned_limits))
        .collect();
    let t_accel = alone.iter().map(|p| p.t_accel).fold(0.0, f64::max);
    let t_jerk = alone.iter().map(|p| p.t_jerk).fold(0.0, f64::max);
    for segment in chain.iter_mut() {
        segment.profile = with_ramp(
            segment.displacement,
            &segment.planned_limits,
            t_accel,
            t_jerk,
        );
    }
    Ok(())
}

/// Start times, durations and chain spans; returns the trajectory's duration.
fn lay_out_timeline(
    segments: &mut [PlannedSegment],
    chains: &mut [Chain],
    planner: Planner,
) -> f64 {
    let mut t = 0.0;
    let count = segments.len();
    for index in 0..count {
        let segment = &mut segments[index];
        segment.t_start = t;
        let motion_end = t + segment.profile.t_total;
        t = if segment.blend_into_next {
            motion_end - segment.profile.t_accel
        } else {
            let mut end = motion_end + segment.spec.dwell;
            if planner == Planner::Seed {
                end += SEED_END_HOLD_S;
                if index + 1 < count && segments[index + 1].mode == Mode::Joint {
                    end += SEED_JOINT_GAP_S;
                }
            }
            end
        };
    }
    let duration = t;
    for index in 0..count {
        let next_start = segments
            .get(index + 1)
            .map_or(duration, |next| next.t_start);
        segments[index].duration = next_start - segments[index].t_start;
    }
    for chain in chains.iter_mut() {
        chain.t_start = segments[chain.first].t_start;
        chain.t_end = segments[chain.last].t_start + segments[chain.last].duration;
    }
    duration
}
