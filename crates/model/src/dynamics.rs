//! The dynamic model (DESIGN §8), the f64 reference: inverse dynamics from the principle of
//! virtual power, exact for uniform slender rods, with the lumped textbook model beside it.
//! Its f32 twin is `shaders/dynamics.wgsl`.
//!
//! The parts every architecture shares live here: the rod pairs and the platform
//! ([`rods_and_platform`]) and the at-rest affine form E = K·a + G with its worst cases. An
//! architecture supplies only its actuated bodies: each leg's joint motion and the motion of
//! the rod's actuated end ([`LegMotion`]), and how the force at that end and the body's own
//! inertia and weight become an effort (`crate::linear_dynamics` for carriages on rails).
//!
//! A rod of mass m between ends a and b, rigid, uniform and slender (inertia m·L²/12 about
//! any axis through its centre perpendicular to it, none about its own axis), has the
//! kinetic energy (m/6)(|v_a|² + v_a·v_b + |v_b|²): in its ends' coordinates its mass matrix
//! is the constant (m/6)[[2, 1], [1, 2]]. So the forces at its ends are
//! F_a = (m/6)(2a_a + a_b) − (m/2)g + μρ̂ and F_b = (m/6)(a_a + 2a_b) − (m/2)g − μρ̂, the
//! axial μ being what the rest of the robot sets. The lumped model puts m/2 at each end and
//! drops the term −(m/12)|v_b − v_a|² that this leaves out.

use glam::DVec3;

use crate::errors::DynamicsError;
use crate::geometry::{Architecture, Masses, MAX_LENGTH_MM};
use crate::linear_dynamics;
use crate::robot::{Joints, Model, Point};

/// g, mm/s², along +z (down, the seed's frame).
pub const GRAVITY_MM_S2: f64 = 9810.0;

/// Newtons per kg·mm/s².
pub const N_PER_KG_MM_S2: f64 = 1e-3;

/// The largest speed (mm/s) or acceleration (mm/s²) a state may hold, per component.
pub const MAX_RATE: f64 = 1e9;

/// Below this |det[ρ̂₁ ρ̂₂ ρ̂₃]| the rods cannot hold the platform: a type-2 singularity.
pub const SINGULAR_T2: f64 = 1e-12;

/// How the rods' mass enters.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum RodModel {
    /// Uniform slender rods with their inertia (the reference).
    #[default]
    Exact,
    /// Each rod split half to its carriage, half to the platform; no rod inertia.
    Lumped,
}

/// The platform's motion: position mm, velocity mm/s, acceleration mm/s².
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct State {
    pub p: Point,
    pub v: DVec3,
    pub a: DVec3,
}

impl State {
    /// At rest at `p`.
    pub fn at_rest(p: Point) -> Self {
        State {
            p,
            ..State::default()
        }
    }

    /// Every component finite, the position within [`MAX_LENGTH_MM`], the rates within
    /// [`MAX_RATE`].
    pub fn validate(&self) -> Result<(), DynamicsError> {
        let fields = [
            ("p", self.p, MAX_LENGTH_MM),
            ("v", self.v, MAX_RATE),
            ("a", self.a, MAX_RATE),
        ];
        for (field, value, limit) in fields {
            for (axis, component) in ["x", "y", "z"].iter().zip(value.to_array()) {
                if !(component.is_finite() && component.abs() <= limit) {
                    return Err(DynamicsError::StateOutOfRange {
                        field: format!("{field}.{axis}"),
                        value: component,
                        limit,
                    });
                }
            }
        }
        Ok(())
    }
}

/// Friction per actuator, entering the effort as c·q̇ + F_c·sign(q̇).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Friction {
    /// N per mm/s (linear) of joint rate.
    pub viscous: f64,
    /// N against the motion; none at rest.
    pub coulomb: f64,
}

/// What the inverse dynamics gives for one state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Forces {
    /// Joint values, rates and accelerations (mm, mm/s, mm/s² on a linear delta).
    pub q: Joints,
    pub q_dot: [f64; 3],
    pub q_ddot: [f64; 3],
    /// The actuator efforts (N along +wᵢ on a linear delta), friction included.
    pub effort: [f64; 3],
    /// Tᵢ = −fᵢ·ρ̂ᵢ, the force leg i's rod pair exerts on the platform along its rod, N:
    /// tension positive.
    pub leg_force: [f64; 3],
    /// Σ effortᵢ·q̇ᵢ, W.
    pub power_w: f64,
}

/// One leg's actuated side, as its architecture gives it (internal units: mm, s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct LegMotion {
    pub q: f64,
    pub q_dot: f64,
    pub q_ddot: f64,
    /// ρ: from the rod pair's actuated end (carriage pivot, elbow) to its platform end.
    pub rod: DVec3,
    /// The acceleration of the rod pair's actuated end.
    pub end_acc: DVec3,
}

/// The masses of one evaluation, kg, as the rod model assigns them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Bodies {
    /// Platform and payload, with the rods' halves in the lumped model.
    pub platform: f64,
    /// The rod pair of one leg, as a body with inertia (0 in the lumped model).
    pub pair: f64,
    /// What each actuated body carries beyond its own mass (the lumped rods' halves).
    pub actuated_extra: f64,
    /// Gravity, mm/s² (0 for the acceleration-only part of the affine form).
    pub gravity: f64,
}

impl Bodies {
    pub(crate) fn new(masses: &Masses, rods: RodModel, gravity: f64) -> Self {
        let platform = masses.platform_kg + masses.payload_kg;
        match rods {
            RodModel::Exact => Bodies {
                platform,
                pair: 2.0 * masses.rod_kg,
                actuated_extra: 0.0,
                gravity,
            },
            RodModel::Lumped => Bodies {
                platform: platform + 3.0 * masses.rod_kg,
                pair: 0.0,
                actuated_extra: masses.rod_kg,
                gravity,
            },
        }
    }
}

/// What the rod pairs carry: per leg, the force a pair receives at its actuated end and its
/// tension along ρ̂ (kg·mm/s²).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct LegLoads {
    pub at_actuated_end: [DVec3; 3],
    pub tension: [f64; 3],
}

/// The rod pairs and the platform, for any architecture: the platform's equation of motion
/// M(a − g) = Σ fᵢ with fᵢ = −(m/6)(a_a + 2a) + (m/2)g + μᵢρ̂ᵢ solved for the axial μ.
pub(crate) fn rods_and_platform(
    legs: &[LegMotion; 3],
    a: DVec3,
    bodies: &Bodies,
) -> Result<LegLoads, DynamicsError> {
    let g = DVec3::Z * bodies.gravity;
    let m = bodies.pair;
    let hat = legs.map(|leg| leg.rod.normalize());
    let det = hat[0].dot(hat[1].cross(hat[2]));
    // Not above the threshold, NaN included.
    if det.abs().partial_cmp(&SINGULAR_T2) != Some(std::cmp::Ordering::Greater) {
        return Err(DynamicsError::TypeTwo { t2: det.abs() });
    }
    let mut rhs = bodies.platform * (a - g);
    for leg in legs {
        rhs += (m / 6.0) * (leg.end_acc + 2.0 * a) - (m / 2.0) * g;
    }
    let mu: [f64; 3] =
        std::array::from_fn(|i| hat[(i + 1) % 3].cross(hat[(i + 2) % 3]).dot(rhs) / det);
    Ok(LegLoads {
        at_actuated_end: std::array::from_fn(|i| {
            (m / 6.0) * (2.0 * legs[i].end_acc + a) - (m / 2.0) * g + mu[i] * hat[i]
        }),
        tension: std::array::from_fn(|i| {
            (m / 6.0) * (legs[i].end_acc + 2.0 * a).dot(hat[i]) - (m / 2.0) * g.dot(hat[i]) - mu[i]
        }),
    })
}

/// The legs' motion, the efforts and the leg forces of one state.
type Solved = ([LegMotion; 3], [f64; 3], [f64; 3]);

/// The efforts and leg forces of `state` without friction, kg·mm/s², and the legs' motion.
fn solve(
    model: &Model,
    masses: &Masses,
    state: &State,
    rods: RodModel,
    gravity: f64,
) -> Result<Solved, DynamicsError> {
    let bodies = Bodies::new(masses, rods, gravity);
    match model.geometry.architecture {
        Architecture::LinearDelta => {
            let legs = linear_dynamics::leg_motions(model, state)?;
            let loads = rods_and_platform(&legs, state.a, &bodies)?;
            let mass = masses.slider_kg + bodies.actuated_extra;
            let effort = linear_dynamics::efforts(model, &legs, &loads, mass, gravity);
            Ok((legs, effort, loads.tension))
        }
    }
}

/// The inverse dynamics of `state` (DESIGN §8): efforts, leg forces and power. `masses`
/// carries the payload of this state. Fails where IK does, and at singularities.
pub fn inverse_dynamics(
    model: &Model,
    masses: &Masses,
    friction: Friction,
    state: &State,
    rods: RodModel,
) -> Result<Forces, DynamicsError> {
    state.validate()?;
    masses.validate().map_err(DynamicsError::Masses)?;
    let (legs, effort, tension) = solve(model, masses, state, rods, GRAVITY_MM_S2)?;
    let effort: [f64; 3] = std::array::from_fn(|i| {
        let rate = legs[i].q_dot;
        let coulomb = if rate == 0.0 {
            0.0
        } else {
            friction.coulomb * rate.signum()
        };
        effort[i] * N_PER_KG_MM_S2 + friction.viscous * rate + coulomb
    });
    let q_dot = legs.map(|leg| leg.q_dot);
    Ok(Forces {
        q: legs.map(|leg| leg.q),
        q_dot,
        q_ddot: legs.map(|leg| leg.q_ddot),
        effort,
        leg_force: tension.map(|t| t * N_PER_KG_MM_S2),
        // N·mm/s → W.
        power_w: (0..3).map(|i| effort[i] * q_dot[i]).sum::<f64>() * 1e-3,
    })
}

/// At rest the efforts and leg forces are affine in the acceleration:
/// Eᵢ = Kᵢ·a + Gᵢ and Tᵢ = K_Tᵢ·a + G_Tᵢ (N, a in mm/s²). Friction does not enter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RestAffine {
    pub effort_k: [DVec3; 3],
    pub effort_g: [f64; 3],
    pub leg_k: [DVec3; 3],
    pub leg_g: [f64; 3],
}

/// [`RestAffine`] at `p`: the weight with a = 0, then each axis of a with gravity off.
pub fn rest_affine(
    model: &Model,
    masses: &Masses,
    p: Point,
    rods: RodModel,
) -> Result<RestAffine, DynamicsError> {
    State::at_rest(p).validate()?;
    masses.validate().map_err(DynamicsError::Masses)?;
    let (_, effort_g, leg_g) = solve(model, masses, &State::at_rest(p), rods, GRAVITY_MM_S2)?;
    let mut effort_k = [DVec3::ZERO; 3];
    let mut leg_k = [DVec3::ZERO; 3];
    for axis in 0..3 {
        let a = DVec3::AXES[axis];
        let state = State {
            p,
            v: DVec3::ZERO,
            a,
        };
        let (_, effort, tension) = solve(model, masses, &state, rods, 0.0)?;
        for leg in 0..3 {
            effort_k[leg][axis] = effort[leg] * N_PER_KG_MM_S2;
            leg_k[leg][axis] = tension[leg] * N_PER_KG_MM_S2;
        }
    }
    Ok(RestAffine {
        effort_k,
        effort_g: effort_g.map(|e| e * N_PER_KG_MM_S2),
        leg_k,
        leg_g: leg_g.map(|t| t * N_PER_KG_MM_S2),
    })
}

/// The per-sample dynamics of a map (DESIGN §9's arrays), N and mm/s².
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DynamicsSample {
    /// maxᵢ |Gᵢ|: the largest effort that holds the platform still.
    pub effort_hold: f64,
    /// maxᵢ (|Gᵢ| + A‖Kᵢ‖): the largest effort over every |a| ≤ A.
    pub effort_worst: f64,
    /// maxᵢ (G_Tᵢ + A‖K_Tᵢ‖), or 0 where no leg is ever in tension.
    pub leg_tension_worst: f64,
    /// maxᵢ (−G_Tᵢ + A‖K_Tᵢ‖), or 0 where no leg is ever in compression.
    pub leg_compression_worst: f64,
    /// minᵢ (E_max − |Gᵢ|)/‖Kᵢ‖, 0 where the limit cannot hold the weight; NaN without one.
    pub accel_max: f64,
}

impl RestAffine {
    /// The map's values for accelerations of magnitude ≤ `accel` (mm/s²) and an optional
    /// effort limit.
    pub fn sample(&self, accel: f64, effort_max: Option<f64>) -> DynamicsSample {
        let max3 = |f: &dyn Fn(usize) -> f64| (0..3).map(f).fold(f64::NEG_INFINITY, f64::max);
        let gain = |k: DVec3| accel * k.length();
        DynamicsSample {
            effort_hold: max3(&|i| self.effort_g[i].abs()),
            effort_worst: max3(&|i| self.effort_g[i].abs() + gain(self.effort_k[i])),
            leg_tension_worst: max3(&|i| self.leg_g[i] + gain(self.leg_k[i])).max(0.0),
            leg_compression_worst: max3(&|i| -self.leg_g[i] + gain(self.leg_k[i])).max(0.0),
            accel_max: match effort_max {
                None => f64::NAN,
                Some(limit) => (0..3)
                    .map(|i| (limit - self.effort_g[i].abs()) / self.effort_k[i].length())
                    .fold(f64::INFINITY, f64::min)
                    .max(0.0),
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Geometry;

    /// At rest the efforts do the virtual work of the weight: Σ Fᵢ·∂qᵢ/∂p = ∂V/∂p, with
    /// V = −g·(Σ mᵢzᵢ) over every body's centre of mass, by central differences.
    #[test]
    fn holding_efforts_do_the_weights_virtual_work() {
        let model = Model::new(&Geometry::igus_delta_360()).unwrap();
        let masses = Geometry::igus_delta_360().masses.unwrap();
        let g = GRAVITY_MM_S2;
        let potential = |p: Point| {
            let q = crate::ik(&model, p).unwrap();
            let mut v = -g * (masses.platform_kg + masses.payload_kg) * p.z;
            for (leg, &q) in q.iter().enumerate() {
                let carriage = model.carriage_pivot(leg, q);
                let platform_end = p + model.geometry.effector_radius * model.radial[leg];
                v -= g * masses.slider_kg * carriage.z;
                v -= g * 2.0 * masses.rod_kg * 0.5 * (carriage.z + platform_end.z);
            }
            v * N_PER_KG_MM_S2
        };
        let p = DVec3::new(30.0, -20.0, 380.0);
        let forces = inverse_dynamics(
            &model,
            &masses,
            Friction::default(),
            &State::at_rest(p),
            RodModel::Exact,
        )
        .unwrap();
        let h = 1e-3;
        for axis in 0..3 {
            let step = DVec3::AXES[axis] * h;
            let q_plus = crate::ik(&model, p + step).unwrap();
            let q_minus = crate::ik(&model, p - step).unwrap();
            let work: f64 = (0..3)
                .map(|i| forces.effort[i] * (q_plus[i] - q_minus[i]) / (2.0 * h))
                .sum();
            let dv = (potential(p + step) - potential(p - step)) / (2.0 * h);
            assert!(
                (work - dv).abs() < 1e-6 * (1.0 + dv.abs()),
                "axis {axis}: {work} vs {dv}"
            );
        }
    }
}
