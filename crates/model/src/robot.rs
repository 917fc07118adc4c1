//! The robot as the kinematics see it: a geometry with its per-leg vectors and home pose
//! precomputed, the joint and point types, the reason bits, and the sample a point evaluates
//! to (DESIGN §3). [`crate::kinematics`] builds it and evaluates it per architecture.

use glam::DVec3;

use crate::linear_geometry::LinearGeometry;

/// A platform position (centre of the platform pivots) in mm, base frame, z down.
pub type Point = DVec3;
/// Joint values of legs 1–3 in interface units: carriage travel (mm) on a linear delta,
/// arm angles (degrees) on a rotary one.
pub type Joints = [f64; 3];

/// Reason bits, 4 per leg: bit `4·leg + k`, leg 0-based (see [`reason_bit`]).
pub const REASON_NO_SOLUTION: u32 = 0;
pub const REASON_BELOW_STROKE: u32 = 1;
pub const REASON_ABOVE_STROKE: u32 = 2;
pub const REASON_BALL_JOINT: u32 = 3;
/// Bit 12: the platform lies above the plane of the three rod-sphere centres, so FK's
/// larger-z root is the mirror image and the robot would cross a type-2 singularity to get
/// here from home. Such points are not reachable in the working assembly mode.
pub const REASON_ASSEMBLY_MODE_BIT: u16 = 1 << 12;

/// The bit for reason `kind` (one of the `REASON_*` indices) on 0-based `leg`.
pub const fn reason_bit(leg: usize, kind: u32) -> u16 {
    1 << (4 * leg as u32 + kind)
}

/// A linear geometry with its per-leg unit vectors and home pose precomputed.
#[derive(Debug, Clone)]
pub struct LinearModel {
    pub geometry: LinearGeometry,
    /// uᵢ: radial unit vectors.
    pub radial: [DVec3; 3],
    /// wᵢ: rail directions (unit), pointing toward increasing travel.
    pub rail: [DVec3; 3],
    /// R_b − r_e: the horizontal offset between carriage and platform pivots at s = 0.
    pub pivot_offset: f64,
    /// The platform position at mid-stroke on every rail.
    pub home: Point,
    /// Unit rod directions at home; ball-joint angles are measured from these.
    pub home_rod_dir: [DVec3; 3],
}

impl LinearModel {
    pub fn stroke(&self) -> (f64, f64) {
        (self.geometry.stroke_min, self.geometry.stroke_max)
    }

    /// Sphere centre of leg `leg` at travel `q`: Cᵢ(q) − r_e·uᵢ.
    pub fn sphere_centre(&self, leg: usize, q: f64) -> DVec3 {
        self.pivot_offset * self.radial[leg] + q * self.rail[leg]
    }

    /// Carriage pivot Cᵢ(q) = R_b·uᵢ + q·wᵢ.
    pub fn carriage_pivot(&self, leg: usize, q: f64) -> DVec3 {
        self.geometry.base_radius * self.radial[leg] + q * self.rail[leg]
    }
}

/// Everything a map records about one point (DESIGN §3). Metrics are 0 where unreachable.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Sample {
    /// Joint values where a leg has a real root (0 where it has none), in interface units
    /// (mm of carriage travel, or degrees of arm angle).
    pub q: Joints,
    pub reachable: bool,
    /// Bit field of `reason_bit` flags and [`REASON_ASSEMBLY_MODE_BIT`].
    pub reasons: u16,
    /// 1/κ(J), κ = σmax/σmin.
    pub lci: f64,
    pub sigma_max: f64,
    pub sigma_min: f64,
    /// minᵢ |ρ̂ᵢ·ŵᵢ| (the rail, or the arm's normal n̂ᵢ): 0 at a type-1 (serial) singularity.
    pub t1: f64,
    /// |det[ρ̂₁ ρ̂₂ ρ̂₃]|: 0 at a type-2 (parallel) singularity.
    pub t2: f64,
    /// Largest angle between a rod and its home direction, degrees.
    pub ball_joint_deg: f64,
    /// The smallest distance of any joint value to its limits (mm on a linear delta, degrees
    /// on a rotary one).
    pub stroke_margin: f64,
    /// The reach margin, mm: ≥ 0 exactly where reachable, and defined at every sample, so
    /// that the boundary can be contoured (`linear::reach_margin`).
    pub reach_margin: f64,
}

/// Up to `N` platform positions by lanes (mm): the batch form of the evaluation contract
/// ([`crate::evaluate_lanes`]), lanes `0..len` in use.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LanePoints<const N: usize> {
    pub x: [f64; N],
    pub y: [f64; N],
    pub z: [f64; N],
    pub len: usize,
}

impl<const N: usize> Default for LanePoints<N> {
    fn default() -> Self {
        LanePoints {
            x: [0.0; N],
            y: [0.0; N],
            z: [0.0; N],
            len: 0,
        }
    }
}

impl<const N: usize> LanePoints<N> {
    /// Appends `p`; the caller keeps `len < N`.
    pub fn push(&mut self, p: [f64; 3]) {
        let lane = self.len;
        (self.x[lane], self.y[lane], self.z[lane]) = (p[0], p[1], p[2]);
        self.len += 1;
    }
}

/// What a batch evaluates beyond each sample's class and the metrics of reachable samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LaneNeeds {
    /// Every leg's reason bits and joint value at every sample. Without it, for a robot
    /// without a ball-joint cone, the batch stops evaluating legs once every sample has
    /// failed one, so an unreachable sample's reasons and joint values may lack those of its
    /// later legs (its class, and the bits the per-layer counts look at, are exact).
    pub every_reason: bool,
    /// The reach margin (else 0).
    pub reach_margin: bool,
    /// The ball-joint angle of reachable samples (else 0).
    pub ball_joint_deg: bool,
}

impl LaneNeeds {
    /// The whole contract: what [`crate::evaluate`] returns.
    pub const ALL: LaneNeeds = LaneNeeds {
        every_reason: true,
        reach_margin: true,
        ball_joint_deg: true,
    };
    /// What summary-only maps reduce: classes, the counts' reason bits and the metrics of
    /// reachable samples but the ball-joint angle.
    pub const SUMMARY: LaneNeeds = LaneNeeds {
        every_reason: false,
        reach_margin: false,
        ball_joint_deg: false,
    };
}

/// The samples of a [`LanePoints`] batch by lanes: [`Sample`]'s fields, `reasons == 0`
/// exactly where reachable.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LaneSamples<const N: usize> {
    pub reasons: [u16; N],
    /// Joint values by leg, then lane.
    pub q: [[f64; N]; 3],
    pub lci: [f64; N],
    pub sigma_max: [f64; N],
    pub sigma_min: [f64; N],
    pub t1: [f64; N],
    pub t2: [f64; N],
    pub ball_joint_deg: [f64; N],
    pub stroke_margin: [f64; N],
    pub reach_margin: [f64; N],
}

impl<const N: usize> Default for LaneSamples<N> {
    fn default() -> Self {
        LaneSamples {
            reasons: [0; N],
            q: [[0.0; N]; 3],
            lci: [0.0; N],
            sigma_max: [0.0; N],
            sigma_min: [0.0; N],
            t1: [0.0; N],
            t2: [0.0; N],
            ball_joint_deg: [0.0; N],
            stroke_margin: [0.0; N],
            reach_margin: [0.0; N],
        }
    }
}

impl<const N: usize> LaneSamples<N> {
    /// Every lane back to its default, in place (no temporary of the whole batch).
    pub fn clear(&mut self) {
        self.clear_but(0);
    }

    /// [`LaneSamples::clear`], but for the joint values and the reach margin of lanes
    /// `0..written`, which the caller is about to write.
    pub fn clear_but(&mut self, written: usize) {
        let written = written.min(N);
        self.reasons.fill(0);
        for values in self.q.iter_mut().chain([&mut self.reach_margin]) {
            values[written..].fill(0.0);
        }
        for values in [
            &mut self.lci,
            &mut self.sigma_max,
            &mut self.sigma_min,
            &mut self.t1,
            &mut self.t2,
            &mut self.ball_joint_deg,
            &mut self.stroke_margin,
        ] {
            values.fill(0.0);
        }
    }

    /// Lane `lane` as a [`Sample`].
    pub fn sample(&self, lane: usize) -> Sample {
        Sample {
            q: std::array::from_fn(|leg| self.q[leg][lane]),
            reachable: self.reasons[lane] == 0,
            reasons: self.reasons[lane],
            lci: self.lci[lane],
            sigma_max: self.sigma_max[lane],
            sigma_min: self.sigma_min[lane],
            t1: self.t1[lane],
            t2: self.t2[lane],
            ball_joint_deg: self.ball_joint_deg[lane],
            stroke_margin: self.stroke_margin[lane],
            reach_margin: self.reach_margin[lane],
        }
    }

    /// Lane `lane` set to `sample` (the one-lane case of a batch).
    pub fn set_sample(&mut self, lane: usize, sample: &Sample) {
        for leg in 0..3 {
            self.q[leg][lane] = sample.q[leg];
        }
        self.reasons[lane] = sample.reasons;
        self.lci[lane] = sample.lci;
        self.sigma_max[lane] = sample.sigma_max;
        self.sigma_min[lane] = sample.sigma_min;
        self.t1[lane] = sample.t1;
        self.t2[lane] = sample.t2;
        self.ball_joint_deg[lane] = sample.ball_joint_deg;
        self.stroke_margin[lane] = sample.stroke_margin;
        self.reach_margin[lane] = sample.reach_margin;
    }
}
