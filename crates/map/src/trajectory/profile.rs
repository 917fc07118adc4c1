//! Synchronised velocity profiles. Every planner yields one [`SyncProfile`]: a normalised
//! motion s(t) from 0 to 1 that all three axes share, each scaled by its own displacement,
//! so the axes start, finish, and switch phases together (the seed's idea). Axis i then
//! moves at v_i = d_i·s'(t) and cruises at d_i/(T − Ta).
//!
//! - [`seed_sync`] is the seed's `trajectory_gen`, arithmetic reproduced line by line.
//! - [`time_optimal`] is the corrected version: the shortest synchronised profile that keeps
//!   every axis within its v, a (and j) limits. Where the seed's profile is within the limits
//!   the two coincide; where it is not, the seed had an axis over its limit.
//! - [`with_ramp`] is the same with an imposed ramp, used to align blended segments.

/// The shared shape of a synchronised move (times in s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SyncProfile {
    /// Ta: duration of the acceleration ramp; the deceleration ramp mirrors it.
    pub t_accel: f64,
    /// Tj: duration of each jerk phase inside a ramp (0 for a trapezoid).
    pub t_jerk: f64,
    /// T: total motion time.
    pub t_total: f64,
}

/// s and its time derivatives at one instant (per unit displacement).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ProfileState {
    pub position: f64,
    pub velocity: f64,
    pub acceleration: f64,
    pub jerk: f64,
}

impl ProfileState {
    /// Adds `d·self` (an axis with displacement `d`) to `out` (position, v, a, j).
    pub fn scaled(&self, d: f64) -> [f64; 4] {
        [
            d * self.position,
            d * self.velocity,
            d * self.acceleration,
            d * self.jerk,
        ]
    }
}

impl SyncProfile {
    /// No motion at all (a zero-length segment under the corrected planners).
    pub const STILL: SyncProfile = SyncProfile {
        t_accel: 0.0,
        t_jerk: 0.0,
        t_total: 0.0,
    };

    /// 1/(T − Ta): the cruise rate of s, so that axis i cruises at d_i·rate. 0 when still.
    pub fn cruise_rate(&self) -> f64 {
        let span = self.t_total - self.t_accel;
        if span > 0.0 {
            1.0 / span
        } else {
            0.0
        }
    }

    /// Peak of s'': the ramp's constant acceleration, V/(Ta − Tj).
    pub fn peak_acceleration(&self) -> f64 {
        let mean_ramp = self.t_accel - self.t_jerk;
        if mean_ramp > 0.0 {
            self.cruise_rate() / mean_ramp
        } else {
            0.0
        }
    }

    /// Peak of |s'''|: A/Tj; 0 for a trapezoid (its jerk is a Dirac impulse, not sampled).
    pub fn peak_jerk(&self) -> f64 {
        if self.t_jerk > 0.0 {
            self.peak_acceleration() / self.t_jerk
        } else {
            0.0
        }
    }

    /// s(t) and its derivatives; s = 0 before the move and 1 after it.
    pub fn eval(&self, t: f64) -> ProfileState {
        if self.t_total <= 0.0 || t >= self.t_total {
            return ProfileState {
                position: if t >= 0.0 { 1.0 } else { 0.0 },
                ..ProfileState::default()
            };
        }
        if t <= 0.0 {
            return ProfileState::default();
        }
        if t <= self.t_accel {
            return self.ramp(t);
        }
        let cruise_end = self.t_total - self.t_accel;
        let v = self.cruise_rate();
        if t <= cruise_end {
            return ProfileState {
                position: 0.5 * v * self.t_accel + v * (t - self.t_accel),
                velocity: v,
                ..ProfileState::default()
            };
        }
        // The deceleration mirrors the acceleration: s(t) = 1 − s(T − t).
        let mirror = self.ramp(self.t_total - t);
        ProfileState {
            position: 1.0 - mirror.position,
            velocity: mirror.velocity,
            acceleration: -mirror.acceleration,
            jerk: mirror.jerk,
        }
    }

    /// The acceleration ramp, 0 ≤ t ≤ Ta: jerk +J for Tj, acceleration A, jerk −J for Tj.
    fn ramp(&self, t: f64) -> ProfileState {
        let (ta, tj) = (self.t_accel, self.t_jerk);
        let v_cruise = self.cruise_rate();
        let a_peak = self.peak_acceleration();
        let j_peak = self.peak_jerk();
        if t < tj {
            return ProfileState {
                position: j_peak * t * t * t / 6.0,
                velocity: 0.5 * j_peak * t * t,
                acceleration: j_peak * t,
                jerk: j_peak,
            };
        }
        if t <= ta - tj {
            let u = t - tj;
            let v1 = 0.5 * a_peak * tj;
            let s1 = a_peak * tj * tj / 6.0;
            return ProfileState {
                position: s1 + v1 * u + 0.5 * a_peak * u * u,
                velocity: v1 + a_peak * u,
                acceleration: a_peak,
                jerk: 0.0,
            };
        }
        // The last jerk phase mirrors the first about the end of the ramp.
        let tau = ta - t;
        ProfileState {
            position: 0.5 * v_cruise * ta - (v_cruise * tau - j_peak * tau * tau * tau / 6.0),
            velocity: v_cruise - 0.5 * j_peak * tau * tau,
            acceleration: j_peak * tau,
            jerk: -j_peak,
        }
    }
}

/// The seed's per-axis times, before synchronisation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SeedAxis {
    /// Ta(i): the seed's accelerate time for this axis alone.
    pub t_accel: f64,
    /// T(i): the seed's total time for this axis alone.
    pub t_total: f64,
}

/// The seed's `trajectory_gen` result for one segment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SeedSync {
    pub axes: [SeedAxis; 3],
    /// `max_acceleration_time`.
    pub t_accel: f64,
    /// `max_total_time`.
    pub t_total: f64,
    /// The recalculated `local_max_v`: the synchronised cruise velocity per axis (signed).
    pub v_cruise: [f64; 3],
    /// The recalculated `local_max_a`: the synchronised acceleration per axis (signed).
    pub a_accel: [f64; 3],
}

impl SeedSync {
    pub fn profile(&self) -> SyncProfile {
        SyncProfile {
            t_accel: self.t_accel,
            t_jerk: 0.0,
            t_total: self.t_total,
        }
    }
}

/// One axis of the seed's `trajectory_gen`, lines 88–104, in its own arithmetic: limits are
/// negated for a negative displacement, so every quotient below is positive.
///
/// A zero displacement takes the short-move branch (0 ≥ v²/a is false) and gives
/// Ta = √(0/a) = 0, T = 0: harmless for one axis, 0/0 in [`seed_sync`] when all three are 0.
pub fn seed_axis(displacement: f64, v_max: f64, a_max: f64) -> SeedAxis {
    let (v, a) = if displacement < 0.0 {
        (-v_max, -a_max)
    } else {
        (v_max, a_max)
    };
    if displacement.abs() >= (v * v / a).abs() {
        SeedAxis {
            t_accel: v / a,
            t_total: (displacement * a + v * v) / (a * v),
        }
    } else {
        let t_accel = (displacement / a).sqrt();
        SeedAxis {
            t_accel,
            t_total: 2.0 * t_accel,
        }
    }
}

/// The seed's synchronisation, lines 106–112: the largest accelerate time and the largest
/// total time of the three axes, then v = d/(T − Ta) and a = d/(Ta·(T − Ta)) per axis.
///
/// `None` where that divides 0/0: only when no axis moves (T ≥ 2·Ta on every axis, so
/// T − Ta > 0 as soon as one does).
pub fn seed_sync(displacement: [f64; 3], v_max: [f64; 3], a_max: [f64; 3]) -> Option<SeedSync> {
    let axes: [SeedAxis; 3] =
        std::array::from_fn(|i| seed_axis(displacement[i], v_max[i], a_max[i]));
    let t_accel = axes
        .iter()
        .map(|axis| axis.t_accel)
        .fold(f64::MIN, f64::max);
    let t_total = axes
        .iter()
        .map(|axis| axis.t_total)
        .fold(f64::MIN, f64::max);
    if !(t_accel > 0.0 && t_total > t_accel) {
        return None;
    }
    let v_cruise = displacement.map(|d| d / (t_total - t_accel));
    let a_accel = displacement.map(|d| d / (t_accel * (t_total - t_accel)));
    Some(SeedSync {
        axes,
        t_accel,
        t_total,
        v_cruise,
        a_accel,
    })
}

/// Per-axis limits of the planned space.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisLimits {
    pub v_max: [f64; 3],
    pub a_max: [f64; 3],
    /// `None` plans a trapezoid (no jerk limit).
    pub j_max: Option<[f64; 3]>,
}

/// The binding ratios of a move: D_v = max|d_i|/v_i (s), D_a = max|d_i|/a_i (s²),
/// D_j = max|d_i|/j_i (s³). Axis i keeps its limits iff T − Ta ≥ D_v, (T − Ta)(Ta − Tj) ≥ D_a
/// and (T − Ta)(Ta − Tj)·Tj ≥ D_j, because v = d/(T − Ta), A = v/(Ta − Tj), J = A/Tj.
fn demands(displacement: [f64; 3], limits: &AxisLimits) -> (f64, f64, f64) {
    let worst = |limit: [f64; 3]| {
        (0..3)
            .map(|i| displacement[i].abs() / limit[i])
            .fold(0.0, f64::max)
    };
    let d_v = worst(limits.v_max);
    let d_a = worst(limits.a_max);
    let d_j = limits.j_max.map_or(0.0, worst);
    (d_v, d_a, d_j)
}

/// The shortest synchronised profile within every axis limit. With c = T − Ta and
/// m = Ta − Tj the constraints read c ≥ D_v, c·m ≥ D_a, c·m·Tj ≥ D_j, Tj ≤ m, Ta ≤ c; for a
/// given c the shortest ramp is m = D_a/c, Tj = D_j/D_a while that keeps Tj ≤ m, else
/// m = Tj = √(D_j/c). T = c + Ta(c) grows with c once the ramp fits (Ta ≤ c), so c is the
/// larger of D_v and the c₀ where Ta(c₀) = c₀. Trapezoid (D_j = 0): Ta = D_a/D_v, T = D_v + Ta
/// when D_v² ≥ D_a, else the triangle Ta = √D_a, T = 2·Ta.
pub fn time_optimal(displacement: [f64; 3], limits: &AxisLimits) -> SyncProfile {
    let (d_v, d_a, d_j) = demands(displacement, limits);
    if d_v == 0.0 {
        return SyncProfile::STILL;
    }
    // Below this c the jerk phases fit inside the ramp with a constant-acceleration middle.
    let c_boundary = if d_j > 0.0 {
        d_a * d_a / d_j
    } else {
        f64::INFINITY
    };
    let k = d_j / d_a;
    let c_plateau = 0.5 * (k + (k * k + 4.0 * d_a).sqrt());
    let c_zero = if c_plateau <= c_boundary {
        c_plateau
    } else {
        (4.0 * d_j).cbrt()
    };
    let c = d_v.max(c_zero);
    let (mean_ramp, t_jerk) = if c <= c_boundary {
        (d_a / c, k)
    } else {
        let side = (d_j / c).sqrt();
        (side, side)
    };
    let t_accel = mean_ramp + t_jerk;
    SyncProfile {
        t_accel,
        t_jerk,
        t_total: t_accel + c.max(t_accel),
    }
}

/// The shortest synchronised profile with the ramp imposed (Ta, Tj with Ta ≥ 2·Tj): used to
/// give the segments of a blend the same ramp, so that overlapped ramps add up to a single
/// monotone velocity change. A zero displacement still takes 2·Ta.
pub fn with_ramp(
    displacement: [f64; 3],
    limits: &AxisLimits,
    t_accel: f64,
    t_jerk: f64,
) -> SyncProfile {
    let (d_v, d_a, d_j) = demands(displacement, limits);
    let mean_ramp = t_accel - t_jerk;
    let mut c = d_v.max(t_accel);
    if mean_ramp > 0.0 {
        c = c.max(d_a / mean_ramp);
        if t_jerk > 0.0 {
            c = c.max(d_j / (mean_ramp * t_jerk));
        }
    }
    SyncProfile {
        t_accel,
        t_jerk,
        t_total: t_accel + c,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Integrating the sampled velocity and acceleration must reproduce position and
    /// velocity; a wrong phase formula breaks this.
    #[test]
    fn derivatives_are_consistent() {
        let profile = SyncProfile {
            t_accel: 1.5,
            t_jerk: 0.4,
            t_total: 4.0,
        };
        let h = 1e-6;
        for n in 1..400 {
            let t = n as f64 * 0.01;
            let state = profile.eval(t);
            let before = profile.eval(t - h);
            let after = profile.eval(t + h);
            assert!(((after.position - before.position) / (2.0 * h) - state.velocity).abs() < 1e-6);
            assert!(
                ((after.velocity - before.velocity) / (2.0 * h) - state.acceleration).abs() < 1e-5
            );
        }
        assert!((profile.eval(4.0).position - 1.0).abs() < 1e-15);
        assert!((profile.eval(2.0).position - 0.5).abs() < 1e-12);
    }

    #[test]
    fn time_optimal_equals_seed_when_the_seed_keeps_its_limits() {
        let limits = AxisLimits {
            v_max: [3.0, 7.0, 3.0],
            a_max: [1.0; 3],
            j_max: None,
        };
        let d = [20.0, -130.0, 0.0];
        let seed = seed_sync(d, limits.v_max, limits.a_max).expect("moves");
        let optimal = time_optimal(d, &limits);
        assert!((seed.t_accel - optimal.t_accel).abs() < 1e-12);
        assert!((seed.t_total - optimal.t_total).abs() < 1e-12);
    }
}
