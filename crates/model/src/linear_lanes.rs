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
) {
    #[cfg(target_arch = "x86_64")]
    if N > 1 {
        if std::arch::is_x86_feature_detected!("avx512f") {
            // SAFETY: the CPU has AVX-512F, checked just above.
            return unsafe { evaluate_lanes_avx512(model, points, needs, out) };
        }
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2, checked just above.
            return unsafe { evaluate_lanes_avx2(model, points, needs, out) };
        }
    }
    evaluate_lanes_baseline(model, points, needs, out)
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
) {
    evaluate_lanes_body(model, points, needs, out)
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
) {
    evaluate_lanes_body(model, points, needs, out)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn evaluate_lanes_avx2<const N: usize>(
    model: &LinearModel,
    points: &LanePoints<N>,
    needs: LaneNeeds,
    out: &mut LaneSamples<N>,
) {
    evaluate_lanes_body(model, points, needs, out)
}

/// The lanes of a batch that stage 2 takes, in order (`lane[at]` for `at < len`).
struct Gathered<const N: usize> {
    lane: [usize; N],
    len: usize,
}

/// Stage 2 over `len` points `p` (by axis) with each leg's travel `travel` (its root where
/// it has one, else the vertex bᵢ): the rods, and the point's side of FK's plane.
#[inline(always)]
fn rods_and_side<const N: usize>(
    model: &LinearModel,
    len: usize,
    p: [&[f64; N]; 3],
    travel: &[[f64; N]; 3],
    rods: &mut [[[f64; N]; 3]; 3],
    on_fk_side: &mut [bool; N],
    toward_fk: &mut [f64; N],
) {
    let rod = model.geometry.rod_length;
    // A multiplication by the reciprocal, not a division, in the loop (a constant divisor).
    let inverse_rod_squared = 1.0 / (rod * rod);
    for at in 0..len {
        let p = DVec3::new(p[0][at], p[1][at], p[2][at]);
        let centre: [DVec3; 3] =
            std::array::from_fn(|leg| model.sphere_centre(leg, travel[leg][at]));
        let rod_of: [DVec3; 3] = std::array::from_fn(|leg| p - centre[leg]);
        let det = rod_of[0].dot(rod_of[1].cross(rod_of[2]));
        // z of n = (c₂−c₁)×(c₃−c₁): FK takes the root on the side of n whose z is positive.
        let normal_z = (centre[1] - centre[0]).cross(centre[2] - centre[0]).z;
        let scaled = det * inverse_rod_squared;
        toward_fk[at] = if normal_z >= 0.0 { scaled } else { -scaled };
        on_fk_side[at] = if normal_z >= 0.0 {
            det >= 0.0
        } else {
            det <= 0.0
        };
        for (leg, rod_vector) in rod_of.iter().enumerate() {
            for (axis, value) in rod_vector.to_array().into_iter().enumerate() {
                rods[leg][axis][at] = value;
            }
        }
    }
}

#[inline(always)]
fn evaluate_lanes_body<const N: usize>(
    model: &LinearModel,
    points: &LanePoints<N>,
    needs: LaneNeeds,
    out: &mut LaneSamples<N>,
) {
    let len = points.len.min(N);
    let rod = model.geometry.rod_length;
    let cone = model
        .geometry
        .ball_joint_cone_deg
        .map(|limit| (limit.to_radians().cos(), cone_slack_scale(rod, limit)));
    // Without a cone a sample that fails a leg carries no bit the counts look at.
    let quick = !needs.every_reason && cone.is_none();
    out.clear();
    let mut travel = [[0.0; N]; 3];
    let mut margin = [f64::INFINITY; N];

    // Stage 1: every leg's root, stroke and cone at every point, the loop compiled once per
    // case so that it holds no branch.
    for leg in 0..3 {
        let passing = match (cone, needs.reach_margin) {
            (None, false) => legs::<N, false, false>(
                model,
                leg,
                points,
                (0.0, 0.0),
                out,
                &mut travel,
                &mut margin,
            ),
            (None, true) => legs::<N, false, true>(
                model,
                leg,
                points,
                (0.0, 0.0),
                out,
                &mut travel,
                &mut margin,
            ),
            (Some(cone), false) => {
                legs::<N, true, false>(model, leg, points, cone, out, &mut travel, &mut margin)
            }
            (Some(cone), true) => {
                legs::<N, true, true>(model, leg, points, cone, out, &mut travel, &mut margin)
            }
        };
        if quick && passing == 0 {
            return;
        }
    }

    // Stage 2: the rods, det[ρ₁ρ₂ρ₃] and FK's side where the points pass every leg (every
    // point, for the reach margin: then in place, without a copy).
    let mut gathered = Gathered {
        lane: [0; N],
        len: 0,
    };
    let mut rods = [[[0.0; N]; 3]; 3];
    let mut on_fk_side = [false; N];
    let mut toward_fk = [0.0; N];
    if needs.reach_margin {
        for lane in 0..len {
            gathered.lane[lane] = lane;
        }
        gathered.len = len;
        let p = [&points.x, &points.y, &points.z];
        rods_and_side(
            model,
            len,
            p,
            &travel,
            &mut rods,
            &mut on_fk_side,
            &mut toward_fk,
        );
    } else {
        let (mut p, mut passing_travel) = ([[0.0; N]; 3], [[0.0; N]; 3]);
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
        let p = [&p[0], &p[1], &p[2]];
        let count = gathered.len;
        let (rods, side) = (&mut rods, &mut on_fk_side);
        rods_and_side(model, count, p, &passing_travel, rods, side, &mut toward_fk);
    }
    if needs.reach_margin {
        // Every lane was gathered, in order.
        for lane in 0..len {
            out.reach_margin[lane] = margin[lane].min(toward_fk[lane]);
        }
    }

    // Stage 3: the metrics of the reachable points.
    let mut reachable = [0usize; N];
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
            metrics::<N, SVD_LANES>(model, needs, chunk, &gathered, &rods, out);
        }
    } else {
        for chunk in reachable[..count].chunks(1) {
            metrics::<N, 1>(model, needs, chunk, &gathered, &rods, out);
        }
    }
}

/// Leg `leg`'s root, stroke and (with `CONE`) cone bits at every point, its joint value and
/// travel, and (with `MARGIN`) its slacks folded into `margin`; returns how many points pass
/// every leg so far.
#[inline(always)]
fn legs<const N: usize, const CONE: bool, const MARGIN: bool>(
    model: &LinearModel,
    leg: usize,
    points: &LanePoints<N>,
    (limit_cos, cone_scale): (f64, f64),
    out: &mut LaneSamples<N>,
    travel: &mut [[f64; N]; 3],
    margin: &mut [f64; N],
) -> usize {
    let len = points.len.min(N);
    let (stroke_min, stroke_max) = model.stroke();
    let rod = model.geometry.rod_length;
    let offset = model.pivot_offset * model.radial[leg];
    let (rail, home) = (model.rail[leg], model.home_rod_dir[leg]);
    let (no_solution, below, above, ball_joint) = (
        reason_bit(leg, REASON_NO_SOLUTION),
        reason_bit(leg, REASON_BELOW_STROKE),
        reason_bit(leg, REASON_ABOVE_STROKE),
        reason_bit(leg, REASON_BALL_JOINT),
    );
    // Multiplications by the reciprocals, not divisions, in the loop (constant divisors).
    let (inverse_rod, inverse_two_rod) = (1.0 / rod, 1.0 / (2.0 * rod));
    let mut passing = 0usize;
    for lane in 0..len {
        let p = DVec3::new(points.x[lane], points.y[lane], points.z[lane]);
        let d = p - offset;
        let b = d.dot(rail);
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
        let mut leg_margin = margin[lane]
            .min(discriminant * inverse_two_rod)
            .min(s - stroke_min)
            .min(stroke_max - s);
        if CONE {
            // The cone compares cosines (|ρ| = L on a solved leg).
            let cos_home = (p - model.sphere_centre(leg, s)).dot(home) * inverse_rod;
            bits |= if solved && cos_home < limit_cos {
                ball_joint
            } else {
                0
            };
            leg_margin = leg_margin.min((cos_home - limit_cos) * cone_scale);
        }
        if MARGIN {
            margin[lane] = leg_margin;
        }
        out.q[leg][lane] = if solved { q } else { 0.0 };
        travel[leg][lane] = s;
        let reasons = out.reasons[lane] | bits;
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
    rods: &[[[f64; N]; 3]; 3],
    out: &mut LaneSamples<N>,
) {
    let (stroke_min, stroke_max) = model.stroke();
    // The rods of the chunk by lanes, for the loops across it (lanes past the chunk hold
    // zero rods).
    let mut rod_lanes = [[[0.0; W]; 3]; 3];
    for (w, &at) in chunk.iter().enumerate() {
        for leg in 0..3 {
            for axis in 0..3 {
                rod_lanes[leg][axis][w] = rods[leg][axis][at];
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
