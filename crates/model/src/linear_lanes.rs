//! The linear delta's evaluation contract (DESIGN §3) over lanes: the f64 reference itself,
//! written for a batch of points in structure-of-arrays form, so that its loops run across
//! points and the compiler vectorises them. [`crate::linear`]'s single-point `evaluate` is
//! the one-lane case; every lane gets exactly the values it would get alone.
//!
//! Three stages, each over the lanes still in play: every leg's root and limits at every
//! point; for the points that pass every leg (and, for the reach margin, all of them) the
//! rods, det[ρ₁ρ₂ρ₃] and the assembly mode; for the reachable ones, gathered eight at a time,
//! the Jacobian's singular values ([`singular_values3_lanes`]) and the other metrics.
//!
//! The reach margin (DESIGN §3), mm, is the smallest slack of the constraints that make a
//! point reachable, each scaled to about one mm per mm of travel near its own boundary, so
//! that the map's boundary can be contoured between samples. Per leg: Dᵢ/(2L) (|∇Dᵢ| = 2L
//! where Dᵢ = 0); the stroke slacks of sᵢ*, the root where Dᵢ ≥ 0, else the vertex bᵢ (the
//! root's limit as Dᵢ → 0, so the margin stays continuous there); the cone slack
//! (ρ·ĥ/L − cos θmax)·[`cone_slack_scale`]. Then the assembly mode: L·det[ρ₁ ρ₂ ρ₃]/L³,
//! signed positive on FK's side. Its sign is the sample's class: ≥ 0 exactly where the point
//! is reachable, from the same comparisons.
#![expect(
    clippy::needless_range_loop,
    reason = "a loop over lanes indexes several arrays of the structure of arrays alike"
)]

use glam::DVec3;

use crate::angle::angle_upper;
use crate::linalg::{singular_values3_lanes, RowLanes};
use crate::robot::{
    reason_bit, LaneNeeds, LanePoints, LaneSamples, LinearModel, REASON_ABOVE_STROKE,
    REASON_ASSEMBLY_MODE_BIT, REASON_BALL_JOINT, REASON_BELOW_STROKE, REASON_NO_SOLUTION,
};

/// Angle between a rod and its home direction, degrees (atan2 form: exact near 0°).
pub fn ball_joint_angle_deg(model: &LinearModel, leg: usize, rod: DVec3) -> f64 {
    rod_angle_deg(rod, model.home_rod_dir[leg])
}

/// Angle between `rod` and the unit `home`, degrees, by [`angle_upper`] (branch-free).
#[inline(always)]
fn rod_angle_deg(rod: DVec3, home: DVec3) -> f64 {
    angle_upper(rod.cross(home).length(), rod.dot(home)).to_degrees()
}

/// The cone slack's scale, mm per unit of cosine: L / sin θmax, with sin θmax held ≥ 0.25 so
/// that a cone near 180° (where cos θ is flat in θ) stays finite.
pub fn cone_slack_scale(rod_length: f64, limit_deg: f64) -> f64 {
    rod_length / limit_deg.to_radians().sin().max(0.25)
}

/// Matrices the singular values of a wide batch run side by side: four AVX-512 vectors, so
/// that the rotations' long dependency chains (two square roots and a division each)
/// overlap.
const SVD_LANES: usize = 32;

/// The evaluation contract at each point of `points`, as `needs` asks.
pub(crate) fn evaluate_lanes<const N: usize>(
    model: &LinearModel,
    points: &LanePoints<N>,
    needs: LaneNeeds,
    out: &mut LaneSamples<N>,
    work: &mut LaneWork<N>,
) {
    #[cfg(target_arch = "x86_64")]
    if N > 1 {
        if std::arch::is_x86_feature_detected!("avx512f") {
            // SAFETY: the CPU has AVX-512F, checked just above.
            return unsafe { evaluate_lanes_avx512(model, points, needs, out, work) };
        }
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2, checked just above.
            return unsafe { evaluate_lanes_avx2(model, points, needs, out, work) };
        }
    }
    evaluate_lanes_baseline(model, points, needs, out, work)
}

/// The baseline build, out of line, so that the dispatch above keeps a small stack frame (the
/// body's lanes are tens of KiB of locals, which a call through here would otherwise touch
/// twice).
#[inline(never)]
fn evaluate_lanes_baseline<const N: usize>(
    model: &LinearModel,
    points: &LanePoints<N>,
    needs: LaneNeeds,
    out: &mut LaneSamples<N>,
    work: &mut LaneWork<N>,
) {
    evaluate_lanes_body(model, points, needs, out, work)
}

// The same code compiled for wider vectors (eight or four f64): no fused multiply-add, so
// every operation rounds as in the baseline build and the values are the same bit for bit.

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn evaluate_lanes_avx512<const N: usize>(
    model: &LinearModel,
    points: &LanePoints<N>,
    needs: LaneNeeds,
    out: &mut LaneSamples<N>,
    work: &mut LaneWork<N>,
) {
    evaluate_lanes_body(model, points, needs, out, work)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn evaluate_lanes_avx2<const N: usize>(
    model: &LinearModel,
    points: &LanePoints<N>,
    needs: LaneNeeds,
    out: &mut LaneSamples<N>,
    work: &mut LaneWork<N>,
) {
    evaluate_lanes_body(model, points, needs, out, work)
}

/// The lanes of a batch that stage 2 takes, in order (`lane[at]` for `at < len`).
struct Gathered<const N: usize> {
    lane: [usize; N],
    len: usize,
}

/// The working lanes of a batch's stages: what one stage writes for the next. A caller that
/// evaluates batch after batch keeps one ([`crate::evaluate_lanes_in`]), so that a batch does
/// not first zero its tens of KiB: each stage writes every lane that a later stage reads, so
/// what a batch finds there from the one before is never read.
pub struct LaneWork<const N: usize> {
    /// Each leg's travel (its root where it has one, else the vertex bᵢ), by lane.
    travel: [[f64; N]; 3],
    gathered: Gathered<N>,
    /// Stage 2's FK side and signed det, by gathered lane (stage 3 rebuilds the rods of
    /// the points it takes from their travels, the same operations as stage 2's).
    on_fk_side: [bool; N],
    toward_fk: [f64; N],
    /// The gathered lanes that stage 3 takes.
    reachable: [usize; N],
    /// The passing points and their travels, gathered (without the reach margin).
    passing: [[f64; N]; 3],
    passing_travel: [[f64; N]; 3],
}

impl<const N: usize> Default for LaneWork<N> {
    fn default() -> Self {
        LaneWork {
            travel: [[0.0; N]; 3],
            gathered: Gathered {
                lane: [0; N],
                len: 0,
            },
            on_fk_side: [false; N],
            toward_fk: [0.0; N],
            reachable: [0; N],
            passing: [[0.0; N]; 3],
            passing_travel: [[0.0; N]; 3],
        }
    }
}

/// Stage 2 at one point `p` with its legs' travels: whether `p` is on FK's side of the plane
/// of the sphere centres, and L·det[ρ₁ρ₂ρ₃]/L³ signed positive on that side.
#[inline(always)]
fn side_at(model: &LinearModel, p: DVec3, travel: [f64; 3]) -> (bool, f64) {
    let rod = model.geometry.rod_length;
    // A multiplication by the reciprocal, not a division (a constant divisor).
    let inverse_rod_squared = 1.0 / (rod * rod);
    let centre: [DVec3; 3] = std::array::from_fn(|leg| model.sphere_centre(leg, travel[leg]));
    let rod_of: [DVec3; 3] = std::array::from_fn(|leg| p - centre[leg]);
    let det = rod_of[0].dot(rod_of[1].cross(rod_of[2]));
    // z of n = (c₂−c₁)×(c₃−c₁): FK takes the root on the side of n whose z is positive.
    let normal_z = (centre[1] - centre[0]).cross(centre[2] - centre[0]).z;
    let scaled = det * inverse_rod_squared;
    let toward_fk = if normal_z >= 0.0 { scaled } else { -scaled };
    let on_fk_side = if normal_z >= 0.0 {
        det >= 0.0
    } else {
        det <= 0.0
    };
    (on_fk_side, toward_fk)
}

/// Stage 2 over `len` points `p` (by axis) with each leg's travel `travel` (its root where
/// it has one, else the vertex bᵢ): the point's side of FK's plane.
#[inline(always)]
fn side<const N: usize>(
    model: &LinearModel,
    len: usize,
    (p, travel): StagedLanes<N>,
    (on_fk_side, toward_fk): SideLanes<N>,
) {
    for at in 0..len {
        let point = DVec3::new(p[0][at], p[1][at], p[2][at]);
        let travel = [travel[0][at], travel[1][at], travel[2][at]];
        let (side, toward) = side_at(model, point, travel);
        (on_fk_side[at], toward_fk[at]) = (side, toward);
    }
}

/// Stage 2's outputs by lane: FK's side and the signed det.
type SideLanes<'a, const N: usize> = (&'a mut [bool; N], &'a mut [f64; N]);

/// The points stage 2 took and their legs' travels, by gathered lane (by axis, by leg):
/// stage 3 rebuilds a point's rods from them.
type StagedLanes<'a, const N: usize> = ([&'a [f64; N]; 3], &'a [[f64; N]; 3]);

/// Stages 1 and 2 in one pass for the reach margin (every point takes both): each point's
/// three legs, then its rods and side, and its margin, with the values between the stages
/// kept in registers. The same operations as [`legs`] then [`rods_and_side`]. Returns how
/// many points pass every leg.
#[inline(always)]
fn legs_and_side<const N: usize, const CONE: bool>(
    model: &LinearModel,
    points: &LanePoints<N>,
    cone: (f64, f64),
    out: &mut LaneSamples<N>,
    travel_lanes: &mut [[f64; N]; 3],
    (on_fk_side, toward_fk): SideLanes<N>,
) -> usize {
    let legs: [Leg; 3] = std::array::from_fn(|leg| Leg::new(model, leg, cone));
    let mut passing = 0;
    for lane in 0..points.len.min(N) {
        let p = DVec3::new(points.x[lane], points.y[lane], points.z[lane]);
        let (mut margin, mut reasons, mut travel) = (f64::INFINITY, 0u16, [0.0; 3]);
        for (leg, constants) in legs.iter().enumerate() {
            let root = constants.at::<CONE>(model, p, margin);
            margin = root.margin;
            out.q[leg][lane] = root.q;
            travel[leg] = root.travel;
            reasons |= root.bits;
        }
        out.reasons[lane] = reasons;
        passing += (reasons == 0) as usize;
        let (side, toward) = side_at(model, p, travel);
        (on_fk_side[lane], toward_fk[lane]) = (side, toward);
        for (leg, &travel) in travel.iter().enumerate() {
            travel_lanes[leg][lane] = travel;
        }
        out.reach_margin[lane] = margin.min(toward);
    }
    passing
}

#[inline(always)]
fn evaluate_lanes_body<const N: usize>(
    model: &LinearModel,
    points: &LanePoints<N>,
    needs: LaneNeeds,
    out: &mut LaneSamples<N>,
    work: &mut LaneWork<N>,
) {
    let len = points.len.min(N);
    let rod = model.geometry.rod_length;
    let cone = model
        .geometry
        .ball_joint_cone_deg
        .map(|limit| (limit.to_radians().cos(), cone_slack_scale(rod, limit)));
    // Without a cone a sample that fails a leg carries no bit the counts look at.
    let quick = !needs.every_reason && cone.is_none();
    // With every reason and the margin, every leg writes its joint value, and stage 2 the
    // margin, at every lane of the batch.
    out.clear_but(if needs.every_reason && needs.reach_margin {
        len
    } else {
        0
    });
    let LaneWork {
        travel,
        gathered,
        on_fk_side,
        toward_fk,
        reachable,
        passing: passing_points,
        passing_travel,
    } = work;

    // Stages 1 and 2. With the reach margin, every point takes both, in one pass
    // (`legs_and_side`). Else stage 1 is every leg's root, stroke and cone at every point (the
    // loop compiled once per case so that it holds no branch; without every reason, stopped
    // once no point passes), and stage 2 the rods, det[ρ₁ρ₂ρ₃] and FK's side of the points
    // that pass every leg, gathered.
    gathered.len = 0;
    let cone_or_none = cone.unwrap_or((0.0, 0.0));
    if needs.reach_margin {
        let stage_2 = (&mut *on_fk_side, &mut *toward_fk);
        let passing = match cone {
            None => legs_and_side::<N, false>(model, points, cone_or_none, out, travel, stage_2),
            Some(_) => legs_and_side::<N, true>(model, points, cone_or_none, out, travel, stage_2),
        };
        if passing == 0 {
            // Stage 3 has nothing to take (a tile outside the workspace).
            return;
        }
        // Every lane is gathered, in order.
        for lane in 0..len {
            gathered.lane[lane] = lane;
        }
        gathered.len = len;
    } else {
        for leg in 0..3 {
            let passing = match cone {
                None => legs::<N, false>(model, leg, points, cone_or_none, out, travel),
                Some(_) => legs::<N, true>(model, leg, points, cone_or_none, out, travel),
            };
            if quick && passing == 0 {
                return;
            }
        }
        let p = &mut *passing_points;
        for lane in 0..len {
            if out.reasons[lane] == 0 {
                let at = gathered.len;
                gathered.lane[at] = lane;
                (p[0][at], p[1][at], p[2][at]) = (points.x[lane], points.y[lane], points.z[lane]);
                for leg in 0..3 {
                    passing_travel[leg][at] = travel[leg][lane];
                }
                gathered.len += 1;
            }
        }
        let staged = ([&p[0], &p[1], &p[2]], &*passing_travel);
        side(model, gathered.len, staged, (on_fk_side, toward_fk));
    }
    // The points stage 2 took and their travels, by gathered lane.
    let staged: StagedLanes<N> = if needs.reach_margin {
        ([&points.x, &points.y, &points.z], travel)
    } else {
        (
            [&passing_points[0], &passing_points[1], &passing_points[2]],
            passing_travel,
        )
    };

    // Stage 3: the metrics of the reachable points.
    let mut count = 0;
    for at in 0..gathered.len {
        let lane = gathered.lane[at];
        if out.reasons[lane] != 0 {
            continue;
        }
        if !on_fk_side[at] {
            out.reasons[lane] |= REASON_ASSEMBLY_MODE_BIT;
            continue;
        }
        reachable[count] = at;
        count += 1;
    }
    if N >= SVD_LANES {
        for chunk in reachable[..count].chunks(SVD_LANES) {
            metrics::<N, SVD_LANES>(model, needs, chunk, gathered, staged, out);
        }
    } else {
        for chunk in reachable[..count].chunks(1) {
            metrics::<N, 1>(model, needs, chunk, gathered, staged, out);
        }
    }
}

/// One leg's constants, for [`Leg::at`].
struct Leg {
    leg: usize,
    offset: DVec3,
    rail: DVec3,
    home: DVec3,
    /// Its no-solution, below-stroke, above-stroke and ball-joint bits.
    bits: [u16; 4],
    /// cos θmax and the cone slack's scale (with a cone).
    cone: (f64, f64),
}

/// One leg at one point: its reason bits, joint value (0 without a root), travel (the root,
/// else the vertex bᵢ) and the margin so far with its slacks.
struct LegAt {
    bits: u16,
    q: f64,
    travel: f64,
    margin: f64,
}

impl Leg {
    fn new(model: &LinearModel, leg: usize, cone: (f64, f64)) -> Self {
        Leg {
            leg,
            offset: model.pivot_offset * model.radial[leg],
            rail: model.rail[leg],
            home: model.home_rod_dir[leg],
            bits: [
                REASON_NO_SOLUTION,
                REASON_BELOW_STROKE,
                REASON_ABOVE_STROKE,
                REASON_BALL_JOINT,
            ]
            .map(|reason| reason_bit(leg, reason)),
            cone,
        }
    }

    /// The leg's root, stroke and (with `CONE`) cone at `p`, its slacks folded into `margin`.
    #[inline(always)]
    fn at<const CONE: bool>(&self, model: &LinearModel, p: DVec3, margin: f64) -> LegAt {
        let (stroke_min, stroke_max) = model.stroke();
        let rod = model.geometry.rod_length;
        let [no_solution, below, above, ball_joint] = self.bits;
        let (limit_cos, cone_scale) = self.cone;
        // Multiplications by the reciprocals, not divisions (constant divisors).
        let (inverse_rod, inverse_two_rod) = (1.0 / rod, 1.0 / (2.0 * rod));
        let d = p - self.offset;
        let b = d.dot(self.rail);
        let c = d.length_squared() - rod * rod;
        let discriminant = b * b - c;
        // False for a NaN too.
        let solved = discriminant >= 0.0;
        let root = discriminant.sqrt();
        // b − √D cancels when b > 0; (b − √D)(b + √D) = c gives the same root without it.
        let (cancelling, cancellation_free) = (b - root, c / (b + root));
        let q = if b > 0.0 {
            cancellation_free
        } else {
            cancelling
        };
        let s = if solved { q } else { b };
        let mut bits = if solved { 0 } else { no_solution };
        bits |= if solved && q < stroke_min { below } else { 0 };
        bits |= if solved && q > stroke_max { above } else { 0 };
        let mut margin = margin
            .min(discriminant * inverse_two_rod)
            .min(s - stroke_min)
            .min(stroke_max - s);
        if CONE {
            // The cone compares cosines (|ρ| = L on a solved leg).
            let cos_home = (p - model.sphere_centre(self.leg, s)).dot(self.home) * inverse_rod;
            bits |= if solved && cos_home < limit_cos {
                ball_joint
            } else {
                0
            };
            margin = margin.min((cos_home - limit_cos) * cone_scale);
        }
        LegAt {
            bits,
            q: if solved { q } else { 0.0 },
            travel: s,
            margin,
        }
    }
}

/// Leg `leg`'s root, stroke and (with `CONE`) cone bits at every point, its joint value and
/// travel; returns how many points pass every leg so far. (Without the reach margin: with
/// it, [`legs_and_side`].)
#[inline(always)]
fn legs<const N: usize, const CONE: bool>(
    model: &LinearModel,
    leg: usize,
    points: &LanePoints<N>,
    cone: (f64, f64),
    out: &mut LaneSamples<N>,
    travel: &mut [[f64; N]; 3],
) -> usize {
    let constants = Leg::new(model, leg, cone);
    let mut passing = 0usize;
    for lane in 0..points.len.min(N) {
        let p = DVec3::new(points.x[lane], points.y[lane], points.z[lane]);
        let root = constants.at::<CONE>(model, p, f64::INFINITY);
        out.q[leg][lane] = root.q;
        travel[leg][lane] = root.travel;
        let reasons = out.reasons[lane] | root.bits;
        out.reasons[lane] = reasons;
        passing += (reasons == 0) as usize;
    }
    passing
}

/// The metrics of the reachable points `chunk` (indices into `gathered`), `W` at a time.
#[inline(always)]
fn metrics<const N: usize, const W: usize>(
    model: &LinearModel,
    needs: LaneNeeds,
    chunk: &[usize],
    gathered: &Gathered<N>,
    (p, travel): StagedLanes<N>,
    out: &mut LaneSamples<N>,
) {
    let (stroke_min, stroke_max) = model.stroke();
    // The rods of the chunk by lanes, for the loops across it (lanes past the chunk hold
    // zero rods): p − cᵢ(sᵢ), as stage 2 formed them (`side_at`), the same bits.
    let mut rod_lanes = [[[0.0; W]; 3]; 3];
    for (w, &at) in chunk.iter().enumerate() {
        let point = DVec3::new(p[0][at], p[1][at], p[2][at]);
        for leg in 0..3 {
            let rod = point - model.sphere_centre(leg, travel[leg][at]);
            for (axis, value) in rod.to_array().into_iter().enumerate() {
                rod_lanes[leg][axis][w] = value;
            }
        }
    }
    // Row i of J = ρᵢ/(ρᵢ·aᵢ), across the chunk; lanes past it hold the identity, which no
    // sweep rotates.
    let mut rows: RowLanes<W> = [[[0.0; W]; 3]; 3];
    for (leg, row) in rows.iter_mut().enumerate() {
        let rail = model.rail[leg];
        let rod = &rod_lanes[leg];
        for w in 0..W {
            let along = rod[0][w] * rail.x + rod[1][w] * rail.y + rod[2][w] * rail.z;
            for axis in 0..3 {
                let identity = if axis == leg { 1.0 } else { 0.0 };
                row[axis][w] = if w < chunk.len() {
                    rod[axis][w] / along
                } else {
                    identity
                };
            }
        }
    }
    let sigma = singular_values3_lanes(&mut rows);
    let (mut t1, mut t2, mut ball_joint_deg) = ([0.0; W], [0.0; W], [0.0; W]);
    for w in 0..W {
        let rod: [DVec3; 3] = std::array::from_fn(|leg| {
            DVec3::new(
                rod_lanes[leg][0][w],
                rod_lanes[leg][1][w],
                rod_lanes[leg][2][w],
            )
        });
        let unit: [DVec3; 3] = rod.map(|r| r * r.length().recip());
        t1[w] = (0..3)
            .map(|leg| unit[leg].dot(model.rail[leg]).abs())
            .fold(f64::INFINITY, f64::min);
        t2[w] = unit[0].dot(unit[1].cross(unit[2])).abs();
    }
    if needs.ball_joint_deg {
        // Only the widest leg's angle is turned into degrees; its rod and home direction are
        // selected lane by lane without a branch, so that the loop vectorises (lanes past the
        // chunk hold zero rods and give 0).
        for w in 0..W {
            let mut widest = (f64::INFINITY, DVec3::ZERO, DVec3::ZERO);
            for leg in 0..3 {
                let rod = DVec3::new(
                    rod_lanes[leg][0][w],
                    rod_lanes[leg][1][w],
                    rod_lanes[leg][2][w],
                );
                // The widest has the smallest ρ·ĥ (= L cos θ: no division needed to compare).
                let home = model.home_rod_dir[leg];
                let along_home = rod.dot(home);
                if along_home < widest.0 {
                    widest = (along_home, rod, home);
                }
            }
            ball_joint_deg[w] = rod_angle_deg(widest.1, widest.2);
        }
    }
    for (w, &at) in chunk.iter().enumerate() {
        let lane = gathered.lane[at];
        let [sigma_max, _, sigma_min] = sigma[w];
        out.sigma_max[lane] = sigma_max;
        out.sigma_min[lane] = sigma_min;
        out.lci[lane] = if sigma_max > 0.0 {
            sigma_min / sigma_max
        } else {
            0.0
        };
        out.t1[lane] = t1[w];
        out.t2[lane] = t2[w];
        out.ball_joint_deg[lane] = ball_joint_deg[w];
        out.stroke_margin[lane] = (0..3)
            .map(|leg| out.q[leg][lane])
            .map(|q| (q - stroke_min).min(stroke_max - q))
            .fold(f64::INFINITY, f64::min);
    }
}

/// True when no point of the box [lo, hi] (mm) is at rod length from leg `leg`'s sphere
/// centre for any travel in the stroke: then every point of it has no real root on that leg
/// or its root outside the stroke, and fails the leg. The f64 form of the summary kernel's
/// `box_fails_leg` (shaders/kinematics_linear.wgsl), same bound, same margin: over the stroke
/// the distance to a point is largest at an end of the segment of sphere centres, so "all
/// nearer than L" is exact; "all farther than L" uses two lower bounds of the box-segment
/// distance. The margin, 1e-3·L, is far above the roots' rounding.
pub(crate) fn box_fails_leg(model: &LinearModel, leg: usize, lo: DVec3, hi: DVec3) -> bool {
    let (stroke_min, stroke_max) = model.stroke();
    let rod = model.geometry.rod_length;
    let a = model.sphere_centre(leg, stroke_min);
    let b = model.sphere_centre(leg, stroke_max);
    let margin = 1e-3 * rod;
    let far_a = (lo - a).abs().max((hi - a).abs());
    let far_b = (lo - b).abs().max((hi - b).abs());
    if far_a.length().max(far_b.length()) < rod - margin {
        return true;
    }
    let gap = DVec3::ZERO.max((a.min(b) - hi).max(lo - a.max(b)));
    let centre = 0.5 * (lo + hi);
    let near = gap
        .length()
        .max(segment_distance(centre, a, b) - 0.5 * (hi - lo).length());
    near > rod + margin
}

fn segment_distance(p: DVec3, a: DVec3, b: DVec3) -> f64 {
    let ab = b - a;
    let t = ((p - a).dot(ab) / ab.dot(ab).max(1e-30)).clamp(0.0, 1.0);
    (p - (a + t * ab)).length()
}
