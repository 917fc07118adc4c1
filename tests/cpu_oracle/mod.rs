//! The scalar reference before the lanes (crates/model/src/linear.rs and linalg.rs), verbatim
//! but for names.

use glam::DVec3;

use deltaspace_model::{
    reason_bit, LinearModel, Model, Point, Sample, REASON_ABOVE_STROKE, REASON_ASSEMBLY_MODE_BIT,
    REASON_BALL_JOINT, REASON_BELOW_STROKE, REASON_NO_SOLUTION,
};

fn leg_root(model: &LinearModel, leg: usize, p: Point) -> (f64, Option<f64>) {
    let d = p - model.pivot_offset * model.radial[leg];
    let b = d.dot(model.rail[leg]);
    let rod = model.geometry.rod_length;
    let c = d.length_squared() - rod * rod;
    let discriminant = b * b - c;
    if discriminant.is_nan() || discriminant < 0.0 {
        return (discriminant, None);
    }
    let root = discriminant.sqrt();
    let q = if b > 0.0 { c / (b + root) } else { b - root };
    (discriminant, Some(q))
}

fn rod_vector(model: &LinearModel, leg: usize, p: Point, q: f64) -> DVec3 {
    p - model.sphere_centre(leg, q)
}

fn ball_joint_angle_deg(model: &LinearModel, leg: usize, rod: DVec3) -> f64 {
    let home = model.home_rod_dir[leg];
    rod.cross(home).length().atan2(rod.dot(home)).to_degrees()
}

/// The oracle is the linear delta's: `model` must be one.
pub fn evaluate(model: &Model, p: Point) -> Sample {
    let model = model.linear().expect("the oracle is the linear delta's");
    let (stroke_min, stroke_max) = model.stroke();
    let mut sample = Sample {
        reach_margin: reach_margin(model, p),
        ..Sample::default()
    };
    let mut rods = [DVec3::ZERO; 3];
    let cone_cos = model
        .geometry
        .ball_joint_cone_deg
        .map(|limit| limit.to_radians().cos());
    let mut widest = (f64::INFINITY, 0);
    for (leg, rod_slot) in rods.iter_mut().enumerate() {
        let Some(q) = leg_root(model, leg, p).1 else {
            sample.reasons |= reason_bit(leg, REASON_NO_SOLUTION);
            continue;
        };
        sample.q[leg] = q;
        if q < stroke_min {
            sample.reasons |= reason_bit(leg, REASON_BELOW_STROKE);
        }
        if q > stroke_max {
            sample.reasons |= reason_bit(leg, REASON_ABOVE_STROKE);
        }
        let rod = rod_vector(model, leg, p, q);
        let cos_home = rod.dot(model.home_rod_dir[leg]) / model.geometry.rod_length;
        if cone_cos.is_some_and(|limit| cos_home < limit) {
            sample.reasons |= reason_bit(leg, REASON_BALL_JOINT);
        }
        if cos_home < widest.0 {
            widest = (cos_home, leg);
        }
        *rod_slot = rod;
    }
    if sample.reasons != 0 {
        return sample;
    }
    let det = rods[0].dot(rods[1].cross(rods[2]));
    if !fk_returns_this_mode(model, sample.q, det) {
        sample.reasons |= REASON_ASSEMBLY_MODE_BIT;
        return sample;
    }
    let rows: [DVec3; 3] = std::array::from_fn(|leg| rods[leg] / rods[leg].dot(model.rail[leg]));
    let [sigma_max, _, sigma_min] = singular_values3(rows);
    let unit: [DVec3; 3] = rods.map(DVec3::normalize);
    sample.reachable = true;
    sample.sigma_max = sigma_max;
    sample.sigma_min = sigma_min;
    sample.lci = if sigma_max > 0.0 {
        sigma_min / sigma_max
    } else {
        0.0
    };
    sample.t1 = (0..3)
        .map(|leg| unit[leg].dot(model.rail[leg]).abs())
        .fold(f64::INFINITY, f64::min);
    sample.t2 = unit[0].dot(unit[1].cross(unit[2])).abs();
    sample.ball_joint_deg = ball_joint_angle_deg(model, widest.1, rods[widest.1]);
    sample.stroke_margin = sample
        .q
        .iter()
        .map(|&q| (q - stroke_min).min(stroke_max - q))
        .fold(f64::INFINITY, f64::min);
    sample
}

fn cone_slack_scale(rod_length: f64, limit_deg: f64) -> f64 {
    rod_length / limit_deg.to_radians().sin().max(0.25)
}

fn reach_margin(model: &LinearModel, p: Point) -> f64 {
    let (stroke_min, stroke_max) = model.stroke();
    let rod = model.geometry.rod_length;
    let cone = model
        .geometry
        .ball_joint_cone_deg
        .map(|limit| (limit.to_radians().cos(), cone_slack_scale(rod, limit)));
    let mut margin = f64::INFINITY;
    let mut q = [0.0; 3];
    for (leg, slot) in q.iter_mut().enumerate() {
        let (discriminant, root) = leg_root(model, leg, p);
        let s = root
            .unwrap_or_else(|| (p - model.pivot_offset * model.radial[leg]).dot(model.rail[leg]));
        margin = margin
            .min(discriminant / (2.0 * rod))
            .min(s - stroke_min)
            .min(stroke_max - s);
        if let Some((limit_cos, scale)) = cone {
            let cos_home = rod_vector(model, leg, p, s).dot(model.home_rod_dir[leg]) / rod;
            margin = margin.min((cos_home - limit_cos) * scale);
        }
        *slot = s;
    }
    let rods: [DVec3; 3] = std::array::from_fn(|leg| rod_vector(model, leg, p, q[leg]));
    let det = rods[0].dot(rods[1].cross(rods[2])) / (rod * rod);
    let toward_fk = if fk_normal_z(model, q) >= 0.0 {
        det
    } else {
        -det
    };
    margin.min(toward_fk)
}

fn fk_normal_z(model: &LinearModel, q: [f64; 3]) -> f64 {
    let c: [DVec3; 3] = std::array::from_fn(|leg| model.sphere_centre(leg, q[leg]));
    (c[1] - c[0]).cross(c[2] - c[0]).z
}

fn fk_returns_this_mode(model: &LinearModel, q: [f64; 3], det: f64) -> bool {
    if fk_normal_z(model, q) >= 0.0 {
        det >= 0.0
    } else {
        det <= 0.0
    }
}

const MAX_SWEEPS: usize = 12;

pub fn singular_values3(rows: [DVec3; 3]) -> [f64; 3] {
    let mut v = rows;
    for _ in 0..MAX_SWEEPS {
        let mut rotated = false;
        for (i, j) in [(0, 1), (0, 2), (1, 2)] {
            rotated |= orthogonalise_pair(&mut v, i, j);
        }
        if !rotated {
            break;
        }
    }
    let mut sigma = [v[0].length(), v[1].length(), v[2].length()];
    sigma.sort_by(|a, b| b.total_cmp(a));
    sigma
}

fn orthogonalise_pair(v: &mut [DVec3; 3], i: usize, j: usize) -> bool {
    let alpha = v[i].length_squared();
    let beta = v[j].length_squared();
    let gamma = v[i].dot(v[j]);
    if gamma == 0.0 || gamma.abs() <= f64::EPSILON * (alpha * beta).sqrt() {
        return false;
    }
    let zeta = (beta - alpha) / (2.0 * gamma);
    let t = if zeta.abs() > 1e150 {
        0.5 / zeta
    } else {
        zeta.signum() / (zeta.abs() + (1.0 + zeta * zeta).sqrt())
    };
    let c = 1.0 / (1.0 + t * t).sqrt();
    let s = c * t;
    let (a, b) = (v[i], v[j]);
    v[i] = c * a - s * b;
    v[j] = s * a + c * b;
    true
}
