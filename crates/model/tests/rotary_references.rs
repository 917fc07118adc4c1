//! The rotary reference against two independent implementations, each transcribed here in
//! its own conventions and converted at the boundary:
//!
//! - **Klipper** (Klipper3d/klipper): IK from `klippy/chelper/kin_rotary_delta.c`
//!   (`rotary_stepper_calc_position`, `rotary_two_arm_calc`), FK from
//!   `klippy/kinematics/rotary_delta.py` (`elbow_coord`, `actuator_to_cartesian`) with
//!   `mathutil.trilateration`, and the xy bound `max_xy2` of `RotaryDeltaKinematics`.
//!   Klipper's z points up from the bed with the shoulders at `shoulder_height`, its
//!   `shoulder_radius` is R − r, its tower `angle`s are our azimuths, and its arm angle counts
//!   upward: x_k = x, y_k = y, z_k = shoulder_height − z, angle_k = −q (radians).
//! - **The Trossen Robotics tutorial** (the widely copied C code with `delta_calcAngleYZ`,
//!   `delta_calcInverse`, `delta_calcForward`): its f and e are the sides of the base and
//!   platform triangles, so R = f/(2√3), r = e/(2√3); rf = L_a, re = L_b. Its z is negative
//!   below the base, its leg 1 lies along −y and legs 2, 3 at +120°, +240° from it
//!   (azimuths 270°, 30°, 150°), its angles are degrees, positive downward like ours:
//!   x_t = x, y_t = y, z_t = −z, θ = q. It returns θ in (−90°, 270°): θ > 180° is θ − 360°.
//!
//! Both pick the elbow-out root by the sign of a coordinate (Klipper the larger radial
//! elbow, Trossen the "outer point"), which is our branch where the platform is below the
//! shoulder plane; the comparison runs on reachable points with z > 0.

use deltaspace_model::{
    rotary_evaluate, rotary_fk, rotary_ik, Point, RotaryArchitecture, RotaryGeometry, RotaryModel,
};

mod rotary_common;
use rotary_common::{random_geometry, random_point_near, SplitMix};

/// Klipper's rotary delta parameters (one upper and lower arm length for all three).
struct Klipper {
    shoulder_radius: f64,
    shoulder_height: f64,
    angles_deg: [f64; 3],
    upper_arm: f64,
    lower_arm: f64,
}

/// `rotary_two_arm_calc(dx, dy, upper_arm2, lower_arm2)`: the elbow on the upper-arm circle
/// at lower-arm distance from (dx, dy), the root with the larger scaled elbow x.
fn klipper_two_arm_calc(dx: f64, dy: f64, upper_arm2: f64, lower_arm2: f64) -> f64 {
    let inv_dy = 1.0 / dy;
    let c1 = 0.5 * inv_dy * (dx * dx + dy * dy + upper_arm2 - lower_arm2);
    let c2 = dx * inv_dy;
    let scale = c2 * c2 + 1.0;
    let scaled_elbow_x = c1 * c2 + (scale * upper_arm2 - c1 * c1).sqrt();
    let scaled_elbow_y = c1 * scale - c2 * scaled_elbow_x;
    scaled_elbow_y.atan2(scaled_elbow_x)
}

/// `rotary_stepper_calc_position` for each stepper: Klipper's arm angles (radians) at
/// Klipper's coordinate `c`.
fn klipper_ik(k: &Klipper, c: [f64; 3]) -> [f64; 3] {
    k.angles_deg.map(|angle| {
        let (sin, cos) = angle.to_radians().sin_cos();
        let sjz = c[1] * cos - c[0] * sin;
        let sjx = c[0] * cos + c[1] * sin - k.shoulder_radius;
        let sjy = c[2] - k.shoulder_height;
        let upper_arm2 = k.upper_arm * k.upper_arm;
        let lower_arm2 = k.lower_arm * k.lower_arm;
        klipper_two_arm_calc(sjx, sjy, upper_arm2, lower_arm2 - sjz * sjz)
    })
}

/// `actuator_to_cartesian`: `elbow_coord` of each arm, then `mathutil.trilateration` with
/// its root along −ez.
fn klipper_fk(k: &Klipper, spos: [f64; 3]) -> [f64; 3] {
    let sphere: [[f64; 3]; 3] = std::array::from_fn(|i| {
        let sj_elbow_x = k.upper_arm * spos[i].cos();
        let sj_elbow_y = k.upper_arm * spos[i].sin();
        let angle = k.angles_deg[i].to_radians();
        [
            (sj_elbow_x + k.shoulder_radius) * angle.cos(),
            (sj_elbow_x + k.shoulder_radius) * angle.sin(),
            sj_elbow_y + k.shoulder_height,
        ]
    });
    let radius2 = [k.lower_arm * k.lower_arm; 3];
    let sub = |a: [f64; 3], b: [f64; 3]| [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let mul = |a: [f64; 3], s: f64| [a[0] * s, a[1] * s, a[2] * s];
    let cross = |a: [f64; 3], b: [f64; 3]| {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    };
    let s21 = sub(sphere[1], sphere[0]);
    let s31 = sub(sphere[2], sphere[0]);
    let d = dot(s21, s21).sqrt();
    let ex = mul(s21, 1.0 / d);
    let i = dot(ex, s31);
    let vect_ey = sub(s31, mul(ex, i));
    let ey = mul(vect_ey, 1.0 / dot(vect_ey, vect_ey).sqrt());
    let ez = cross(ex, ey);
    let j = dot(ey, s31);
    let x = (radius2[0] - radius2[1] + d * d) / (2.0 * d);
    let y = (radius2[0] - radius2[2] - x * x + (x - i) * (x - i) + j * j) / (2.0 * j);
    let z = -(radius2[0] - x * x - y * y).sqrt();
    std::array::from_fn(|axis| sphere[0][axis] + ex[axis] * x + ey[axis] * y + ez[axis] * z)
}

/// `max_xy2` of `RotaryDeltaKinematics`: the xy bound Klipper checks moves against.
fn klipper_max_xy(k: &Klipper) -> f64 {
    (k.shoulder_radius + k.upper_arm).min(k.lower_arm - k.shoulder_radius)
}

/// A random geometry with Klipper's tower order (azimuths counter-clockwise from 30°, 150°,
/// 270°, each moved by up to ±8°: Klipper's trilateration takes its root along −(ex × ey),
/// the lower one for towers in that order).
fn klipper_geometry(rng: &mut SplitMix) -> RotaryGeometry {
    let mut geometry = random_geometry(rng, false);
    geometry.azimuths_deg = [30.0, 150.0, 270.0].map(|a| a + rng.range(-8.0, 8.0));
    geometry
}

/// Largest (angle rad, position mm) differences against Klipper over reachable points with
/// z > 0 inside Klipper's xy bound, with our geometry turned into Klipper's by `to_klipper`
/// and our angle into Klipper's by `angle`; and how many points.
fn klipper_differences(
    to_klipper: impl Fn(&RotaryGeometry) -> Klipper,
    angle: impl Fn(f64) -> f64,
) -> (f64, f64, usize) {
    let mut rng = SplitMix::new(31);
    let (mut worst_q, mut worst_p, mut count) = (0.0f64, 0.0f64, 0);
    for _ in 0..24 {
        let geometry = loop {
            let geometry = klipper_geometry(&mut rng);
            if RotaryModel::new(&geometry).is_ok() {
                break geometry;
            }
        };
        let model = RotaryModel::new(&geometry).expect("valid");
        let klipper = to_klipper(&geometry);
        for _ in 0..2000 {
            let p = random_point_near(&model, &mut rng);
            let inside = p.x.hypot(p.y) <= klipper_max_xy(&klipper) && p.z > 1.0;
            let Ok(q) = rotary_ik(&model, p) else {
                continue;
            };
            if !inside {
                continue;
            }
            let coord = [p.x, p.y, klipper.shoulder_height - p.z];
            let theirs = klipper_ik(&klipper, coord);
            for leg in 0..3 {
                worst_q = worst_q.max((angle(q[leg]) - theirs[leg]).abs());
            }
            let back = klipper_fk(&klipper, q.map(&angle));
            let back = Point::new(back[0], back[1], klipper.shoulder_height - back[2]);
            let ours = rotary_fk(&model, q).expect("fk of ik");
            worst_p = worst_p.max((back - ours).length());
            count += 1;
        }
    }
    (worst_q, worst_p, count)
}

fn as_klipper(geometry: &RotaryGeometry) -> Klipper {
    Klipper {
        shoulder_radius: geometry.base_radius - geometry.effector_radius,
        shoulder_height: 300.0,
        angles_deg: geometry.azimuths_deg,
        upper_arm: geometry.upper_arm_length,
        lower_arm: geometry.rod_length,
    }
}

#[test]
fn ik_and_fk_agree_with_klipper() {
    let (worst_q, worst_p, count) = klipper_differences(as_klipper, |q| -q);
    println!("Klipper: {count} points, max |angle difference| {worst_q:.3e} rad, max |FK difference| {worst_p:.3e} mm");
    assert!(count >= 2000, "only {count} points");
    assert!(
        worst_q <= 1e-10 && worst_p <= 1e-9,
        "{worst_q:e} rad, {worst_p:e} mm"
    );
    // Caught: Klipper's angle taken as ours (it counts upward), and R where R − r belongs.
    let (same_sign, _, _) = klipper_differences(as_klipper, |q| q);
    assert!(
        same_sign > 1e-3,
        "the unflipped angle passes ({same_sign:e})"
    );
    let whole_radius = |g: &RotaryGeometry| Klipper {
        shoulder_radius: g.base_radius,
        ..as_klipper(g)
    };
    let (radius, _, _) = klipper_differences(whole_radius, |q| -q);
    assert!(radius > 1e-3, "shoulder_radius = R passes ({radius:e})");
}

/// The tutorial's dimensions: triangle sides f (base) and e (platform), arm rf, rod re.
struct Trossen {
    f: f64,
    e: f64,
    rf: f64,
    re: f64,
    /// tan 30°: exact here; the tutorial's IK writes 0.57735.
    tan30: f64,
}

const SIN120: f64 = 0.866_025_403_784_438_6;
const COS120: f64 = -0.5;
const TAN60: f64 = 1.732_050_807_568_877_2;
const SIN30: f64 = 0.5;

/// `delta_calcAngleYZ`: leg 1's angle (degrees) in the YZ plane; `None` for a point it
/// cannot reach.
fn trossen_angle_yz(t: &Trossen, x0: f64, y0: f64, z0: f64) -> Option<f64> {
    let y1 = -0.5 * t.tan30 * t.f;
    let y0 = y0 - 0.5 * t.tan30 * t.e;
    let a = (x0 * x0 + y0 * y0 + z0 * z0 + t.rf * t.rf - t.re * t.re - y1 * y1) / (2.0 * z0);
    let b = (y1 - y0) / z0;
    let d = -(a + b * y1) * (a + b * y1) + t.rf * (b * b * t.rf + t.rf);
    if d < 0.0 {
        return None;
    }
    let yj = (y1 - a * b - d.sqrt()) / (b * b + 1.0);
    let zj = a + b * yj;
    let turn = if yj > y1 { 180.0 } else { 0.0 };
    Some(180.0 * (-zj / (y1 - yj)).atan() / std::f64::consts::PI + turn)
}

/// `delta_calcInverse`: legs 2 and 3 through leg 1's plane, the point turned by ∓120°.
fn trossen_inverse(t: &Trossen, x0: f64, y0: f64, z0: f64) -> Option<[f64; 3]> {
    Some([
        trossen_angle_yz(t, x0, y0, z0)?,
        trossen_angle_yz(t, x0 * COS120 + y0 * SIN120, y0 * COS120 - x0 * SIN120, z0)?,
        trossen_angle_yz(t, x0 * COS120 - y0 * SIN120, y0 * COS120 + x0 * SIN120, z0)?,
    ])
}

/// `delta_calcForward`: x and y linear in z from the differences of the sphere equations,
/// then the quadratic in z, its lower root.
fn trossen_forward(t: &Trossen, theta: [f64; 3]) -> Option<[f64; 3]> {
    let tt = (t.f - t.e) * (1.0 / 3.0f64.sqrt()) / 2.0;
    let [theta1, theta2, theta3] = theta.map(f64::to_radians);
    let y1 = -(tt + t.rf * theta1.cos());
    let z1 = -t.rf * theta1.sin();
    let y2 = (tt + t.rf * theta2.cos()) * SIN30;
    let x2 = y2 * TAN60;
    let z2 = -t.rf * theta2.sin();
    let y3 = (tt + t.rf * theta3.cos()) * SIN30;
    let x3 = -y3 * TAN60;
    let z3 = -t.rf * theta3.sin();
    let dnm = (y2 - y1) * x3 - (y3 - y1) * x2;
    let w1 = y1 * y1 + z1 * z1;
    let w2 = x2 * x2 + y2 * y2 + z2 * z2;
    let w3 = x3 * x3 + y3 * y3 + z3 * z3;
    let a1 = (z2 - z1) * (y3 - y1) - (z3 - z1) * (y2 - y1);
    let b1 = -((w2 - w1) * (y3 - y1) - (w3 - w1) * (y2 - y1)) / 2.0;
    let a2 = -(z2 - z1) * x3 + (z3 - z1) * x2;
    let b2 = ((w2 - w1) * x3 - (w3 - w1) * x2) / 2.0;
    let a = a1 * a1 + a2 * a2 + dnm * dnm;
    let b = 2.0 * (a1 * b1 + a2 * (b2 - y1 * dnm) - z1 * dnm * dnm);
    let c = (b2 - y1 * dnm) * (b2 - y1 * dnm) + b1 * b1 + dnm * dnm * (z1 * z1 - t.re * t.re);
    let d = b * b - 4.0 * a * c;
    if d < 0.0 {
        return None;
    }
    let z0 = -0.5 * (b + d.sqrt()) / a;
    Some([(a1 * z0 + b1) / dnm, (a2 * z0 + b2) / dnm, z0])
}

/// A random geometry in the tutorial's form: legs at 270°, 30°, 150° (`azimuths_deg`).
fn trossen_geometry(rng: &mut SplitMix, azimuths_deg: [f64; 3]) -> (RotaryGeometry, Trossen) {
    loop {
        let f = rng.range(150.0, 800.0);
        let e = rng.range(0.1, 0.6) * f;
        let rf = rng.range(0.3, 0.9) * f;
        let re = rng.range(1.3, 3.0) * rf;
        let geometry = RotaryGeometry {
            name: String::new(),
            architecture: RotaryArchitecture::RotaryDelta,
            base_radius: f / (2.0 * 3.0f64.sqrt()),
            effector_radius: e / (2.0 * 3.0f64.sqrt()),
            upper_arm_length: rf,
            rod_length: re,
            azimuths_deg,
            joint_min_deg: rng.range(-80.0, -20.0),
            joint_max_deg: rng.range(60.0, 89.0),
            ball_joint_cone_deg: None,
            rod_pair_spacing: None,
            masses: None,
            actuators: None,
        };
        let tan30 = 1.0 / 3.0f64.sqrt();
        if RotaryModel::new(&geometry).is_ok() {
            return (
                geometry,
                Trossen {
                    f,
                    e,
                    rf,
                    re,
                    tan30,
                },
            );
        }
    }
}

/// Largest (angle °, position mm) differences against the tutorial over reachable points
/// with z > 0, our robot's legs at `azimuths_deg`, its z mapped to the tutorial's by
/// `to_trossen_z`, the tutorial's tan 30° from `tan30`; and how many points.
fn trossen_differences(azimuths_deg: [f64; 3], to_trossen_z: f64, tan30: f64) -> (f64, f64, usize) {
    let mut rng = SplitMix::new(32);
    let (mut worst_q, mut worst_p, mut count) = (0.0f64, 0.0f64, 0);
    for _ in 0..24 {
        let (geometry, mut trossen) = trossen_geometry(&mut rng, azimuths_deg);
        trossen.tan30 = tan30;
        let model = RotaryModel::new(&geometry).expect("valid");
        for _ in 0..1000 {
            let p = random_point_near(&model, &mut rng);
            let Ok(q) = rotary_ik(&model, p) else {
                continue;
            };
            if p.z <= 1.0 || !rotary_evaluate(&model, p).reachable {
                continue;
            }
            let q_deg = q.map(f64::to_degrees);
            let Some(theta) = trossen_inverse(&trossen, p.x, p.y, to_trossen_z * p.z) else {
                worst_q = f64::INFINITY;
                continue;
            };
            let theta = theta.map(|t| if t > 180.0 { t - 360.0 } else { t });
            for leg in 0..3 {
                worst_q = worst_q.max((theta[leg] - q_deg[leg]).abs());
            }
            let Some(back) = trossen_forward(&trossen, q_deg) else {
                worst_p = f64::INFINITY;
                continue;
            };
            let back = Point::new(back[0], back[1], back[2] / to_trossen_z);
            worst_p = worst_p.max((back - rotary_fk(&model, q).expect("fk of ik")).length());
            count += 1;
        }
    }
    (worst_q, worst_p, count)
}

#[test]
fn ik_and_fk_agree_with_the_trossen_tutorial() {
    let tutorial = [270.0, 30.0, 150.0];
    let exact = 1.0 / 3.0f64.sqrt();
    let (worst_q, worst_p, count) = trossen_differences(tutorial, -1.0, exact);
    println!("Trossen: {count} points, max |angle difference| {worst_q:.3e}°, max |FK difference| {worst_p:.3e} mm");
    assert!(count >= 2000, "only {count} points");
    assert!(
        worst_q <= 1e-8 && worst_p <= 1e-7,
        "{worst_q:e}°, {worst_p:e} mm"
    );
    // The tutorial's own 0.57735 for tan 30° in its IK moves its angles by up to this much.
    let (rounded, _, _) = trossen_differences(tutorial, -1.0, 0.57735);
    println!("Trossen with its IK's tan30 = 0.57735: max |angle difference| {rounded:.3e}°");
    assert!(rounded <= 1e-3, "{rounded:e}°");
    // Caught: leg 1 along +y, and z not flipped.
    let (plus_y, _, _) = trossen_differences([90.0, 210.0, 330.0], -1.0, exact);
    assert!(plus_y > 1e-3, "leg 1 along +y passes ({plus_y:e}°)");
    let (z_up, _, _) = trossen_differences(tutorial, 1.0, exact);
    assert!(z_up > 1e-3, "an unflipped z passes ({z_up:e}°)");
}
