//! The skeleton's arm as a FABRIK chain with the model constraints of Aristidou,
//! Chrysanthou & Lasenby (2016). See the module docs of [`super`] for the model.

pub use constraints::{ArmConstraints, ElbowHinge, ShoulderCone, CONE_SAMPLES, HINGE_SAMPLES};

use super::rot::{
    arc, best_in_range, channel_axis, compose_dofs, decompose_into, unit_or, unwrap_near, Cone,
};
use super::{
    IkError, IkOptions, Outcome, ReachStatus, Side, SpineMode, TraceKind, TraceStep,
    LEAN_BISECTIONS,
};
use crate::fk::LocalPoses;
use crate::num::Det;
use crate::skeleton::{axis_rotation, Channel, Skeleton};
use glam::{DMat3, DQuat, DVec3};

mod closed_form;
mod constraints;
mod fabrik;
mod finish;
mod numeric;
mod setup;

/// Points of the arm chain: the root, then the end points of [`ARM_BONES`] bones.
pub const ARM_POINTS: usize = 9;
/// Bones of the arm chain, root side first.
pub const ARM_BONES: usize = 8;

/// The chain's points by name (point k + 1 is the end of bone k).
const ROOT: usize = 0;
const LOWERBACK_END: usize = 1;
const UPPERBACK_END: usize = 2;
/// The spine's top (the thorax's end), where the clavicle starts.
const SPINE_TOP: usize = 3;
/// The clavicle's end, where the humerus starts.
const SHOULDER: usize = 4;
/// The chain's shoulder point (the clavicle's end, where the humerus starts): its index
/// in [`ArmChain::positions`].
pub const ARM_SHOULDER: usize = SHOULDER;
/// The humerus's end, the hinge.
const ELBOW: usize = 5;
/// The hand's end: the effector.
const TIP: usize = ARM_POINTS - 1;

/// The chain's bones by name (the spine's are 0 … [`SPINE`] − 1).
const CLAVICLE: usize = 3;
const HUMERUS: usize = 4;
const RADIUS: usize = 5;
const WRIST: usize = 6;
const HAND: usize = 7;
/// Bones 0..SPINE are lowerback, upperback, thorax.
const SPINE: usize = 3;
/// The swivel search's coarse step, and the precision of the boundary after it: 15°/2⁶ ≈
/// 0.2° (what six bisections gave; `boundary` gets there in two or three checks, and stops
/// after at most six rounds). A 5° step solved no more of the test targets and cost a third
/// more time; 30° or 45° steps saved little and lost targets.
const SWIVEL_STEP_DEG: f64 = 15.0;
const SWIVEL_BISECTIONS: usize = 6;
/// Most least-squares steps of the arm's fallback when no swivel is inside the limits (8
/// solved no more targets once the finish had its active set and the crawl handover, and
/// cost a fifth more time).
const REFINE_STEPS: usize = 4;
/// The polish's dofs: spine bend (3), clavicle (2), humerus (3), elbow (1); the arm's
/// start at `POLISH_ARM`.
const POLISH_DOFS: usize = 9;
const POLISH_ARM: usize = 5;
/// Bones whose angles the solver changes (spine, clavicle, humerus, radius); the wrist and
/// hand keep the caller's local rotations.
pub const ARM_SOLVED_BONES: usize = 6;

/// What the solve tells its observer (see [`ArmChain::solve_traced`]).
#[derive(Debug, Clone, Copy)]
enum Event {
    Start,
    Forward(usize),
    Backward(usize),
    /// Back to the best pose: that of a backward pass, or (None) of the finish.
    Best(Option<usize>),
    LeastSquares(usize),
    /// The spine taken back to the least bend that reaches.
    LeastLean,
}

/// What the solver needs of one skeleton bone.
#[derive(Debug, Clone, PartialEq)]
struct Link {
    bone: usize,
    /// Unit direction in the global rest frame, and length (metres).
    dir: DVec3,
    length: f64,
    /// C and C⁻¹ (the bone's `axis` frame).
    c: DQuat,
    c_inv: DQuat,
    dofs: [Channel; 3],
    ndof: usize,
    /// ASF limits, radians (infinite where the file says so).
    limit_lo: [f64; 3],
    limit_hi: [f64; 3],
    /// The elbow of a BVH skeleton (three dofs about the rest axes) solved as a hinge: the
    /// chain's radius turns about the axis its bend shows in the frame, `c`·x, by the one dof;
    /// what the frame's elbow turns besides (a twist about the forearm, `twist`) is carried by
    /// the wrist. `twist` is the identity for every other bone.
    twist: DQuat,
    hinge_set: bool,
    /// No skeleton bone: the hand point of a wrist that ends the arm (length 0, no dofs).
    phantom: bool,
}

/// The human elbow's flexion range (American Academy of Orthopaedic Surgeons, "Joint Motion:
/// Method of Measuring and Recording", 1965: 0–150°), for elbows whose file states no limits.
pub const HUMAN_ELBOW_DEG: (f64, f64) = (0.0, 150.0);

/// The human shoulder's swing for an upper arm whose file states no limits, degrees from the
/// arm held out to the side (American Academy of Orthopaedic Surgeons 1965: horizontal flexion
/// 135°, horizontal extension 45°, abduction to 180° from the side, i.e. 90° above the
/// horizontal; down to the side and 20° across the body, 110°): forward, back, up, down.
pub const HUMAN_SHOULDER_DEG: [f64; 4] = [135.0, 45.0, 90.0, 110.0];

/// The human shoulder's cone ([`HUMAN_SHOULDER_DEG`]) for the upper arm of `side` in its axis
/// frame: a BVH rest frame (world axes, the body facing +z, its left at +x).
fn human_shoulder_cone(side: Side) -> Cone {
    let out = match side {
        Side::Left => DVec3::X,
        Side::Right => DVec3::NEG_X,
    };
    let [forward, back, up, down] = HUMAN_SHOULDER_DEG.map(f64::to_radians);
    Cone {
        u: out,
        t1: DVec3::Z,
        t2: DVec3::Y,
        a_pos: forward,
        a_neg: back,
        b_pos: up,
        b_neg: down,
    }
}

impl Link {
    /// Whether the file states no limits for this bone's dofs.
    fn unlimited(&self) -> bool {
        (0..self.ndof)
            .all(|i| self.limit_lo[i] == f64::NEG_INFINITY && self.limit_hi[i] == f64::INFINITY)
    }

    /// Skeleton bone `b` as a link: its first three rotation dofs and their limits.
    fn of(skeleton: &Skeleton, b: usize) -> Link {
        let bone = &skeleton.bones[b];
        let mut dofs = [Channel::Rx; 3];
        let mut lo = [0.0; 3];
        let mut hi = [0.0; 3];
        let rot: Vec<usize> = (0..bone.dofs.len())
            .filter(|&k| bone.dofs[k].is_rotation())
            .take(3)
            .collect();
        for (i, &k) in rot.iter().enumerate() {
            dofs[i] = bone.dofs[k];
            let (l, h) = bone
                .limits
                .get(k)
                .copied()
                .unwrap_or((-f64::INFINITY, f64::INFINITY));
            lo[i] = l.min(h);
            hi[i] = h.max(l);
        }
        Link {
            bone: b,
            dir: bone.direction.try_normalize().unwrap_or(DVec3::X),
            length: bone.length.max(0.0),
            c: bone.axis_rotation,
            c_inv: bone.axis_rotation.inverse(),
            dofs,
            ndof: rot.len(),
            limit_lo: lo,
            limit_hi: hi,
            twist: DQuat::IDENTITY,
            hinge_set: false,
            phantom: false,
        }
    }

    /// Makes this three-dof elbow a hinge for the frame's local rotation `local`: the axis
    /// n ⟂ the forearm's rest and current directions (in the upper arm's frame), so that
    /// L = R_n(θ₀)·T with T a twist about the forearm's own axis; where the arm is straight,
    /// n = forearm × forward (+z, the core's facing), so that the hinge bends the hand forward.
    /// Its range is [`HUMAN_ELBOW_DEG`] (a three-dof elbow's own limits, if any, are not a
    /// hinge's).
    fn set_hinge(&mut self, local: DQuat) {
        let d = self.dir;
        let now = local * d;
        let n = d
            .cross(now)
            .try_normalize()
            .filter(|_| d.cross(now).length() > 1e-3)
            .or_else(|| d.cross(DVec3::Z).try_normalize())
            .unwrap_or_else(|| d.any_orthonormal_vector());
        let theta = d.cross(now).dot(n).datan2(d.dot(now));
        let bend = DQuat::from_axis_angle(n, theta);
        self.twist = (bend.inverse() * local).normalize();
        self.c = DQuat::from_rotation_arc(DVec3::X, n);
        self.c_inv = self.c.inverse();
        self.dofs = [Channel::Rx; 3];
        self.ndof = 1;
        self.limit_lo = [HUMAN_ELBOW_DEG.0.to_radians(), 0.0, 0.0];
        self.limit_hi = [HUMAN_ELBOW_DEG.1.to_radians(), 0.0, 0.0];
        self.hinge_set = true;
    }

    fn dofs(&self) -> &[Channel] {
        &self.dofs[..self.ndof]
    }
    /// L = C·M·C⁻¹ for dof angles.
    fn local(&self, angles: &[f64; 3]) -> DQuat {
        (self.c * compose_dofs(self.dofs(), angles) * self.c_inv).normalize()
    }
}

/// One configuration of the chain: positions, global and local rotations, dof angles.
#[derive(Debug, Clone, Copy, PartialEq)]
struct State {
    p: [DVec3; ARM_POINTS],
    g: [DQuat; ARM_BONES],
    local: [DQuat; ARM_BONES],
    angles: [[f64; 3]; ARM_BONES],
}

/// The chain root → lowerback → upperback → thorax → clavicle → humerus → radius → wrist →
/// hand of one side, read from a skeleton and one frame of local poses, with the scratch
/// space its solves reuse (no allocation per solve).
#[derive(Debug, Clone)]
pub struct ArmChain {
    side: Side,
    links: [Link; ARM_BONES],
    /// The joint the chain starts at: the root, or the end of the bones below the spine's
    /// three.
    base_joint: usize,
    /// The root's global rotation (the chain's root does not move or turn).
    root_g: DQuat,
    /// Σd, metres.
    reach: f64,
    /// The starting pose as read (solved bones' angles decomposed from the frame's locals,
    /// possibly outside their limits), and with those angles clamped into the limits.
    start_read: State,
    start_clamped: State,
    /// The one the current solve starts from (chosen by the options).
    start: State,
    state: State,
    best: State,
    /// Forward-pass positions.
    fwd: [DVec3; ARM_POINTS],
    /// Ranges of the current solve: ASF limits, narrowed around the start for the spine
    /// and clavicle.
    lo: [[f64; 3]; ARM_BONES],
    hi: [[f64; 3]; ARM_BONES],
    /// The hand's end relative to the elbow, in the radius's frame: P8 − P5 = G_radius · e.
    /// Constant because the wrist and hand keep their local rotations.
    effector: DVec3,
    /// The elbow hinge: the radius's one dof.
    hinge: Channel,
    /// The humerus's elliptical cone, in its axis frame, when its limits define one.
    cone: Option<Cone>,
    /// The cone the current solve uses (none when turned off, or when widened limits must
    /// admit a start outside it).
    active_cone: Option<Cone>,
    /// The options the start, ranges and cone above were set up for (a solve with the same
    /// options skips setting them up again).
    prepared_for: Option<IkOptions>,
}

impl ArmChain {
    pub fn side(&self) -> Side {
        self.side
    }

    /// Σd: the chain's length from the root to the hand's end, metres.
    pub fn reach(&self) -> f64 {
        self.reach
    }

    /// The farthest the hand can be from the shoulder (m): the upper arm's length plus the
    /// elbow-to-hand distance (an upper bound: the arm straight).
    pub fn arm_reach(&self) -> f64 {
        self.links[HUMERUS].length + self.effector.length()
    }

    /// The clavicle's length (m).
    pub fn clavicle_length(&self) -> f64 {
        self.links[CLAVICLE].length
    }

    /// Skeleton bone indices of the chain, root side first.
    pub fn bones(&self) -> [usize; ARM_BONES] {
        std::array::from_fn(|k| self.links[k].bone)
    }

    /// Joint indices of the chain's points: its base (the root, or the top of the bones below
    /// the spine's three), then each bone's end.
    pub fn joints(&self) -> [usize; ARM_POINTS] {
        std::array::from_fn(|k| {
            if k == 0 {
                self.base_joint
            } else {
                self.links[k - 1].bone + 1
            }
        })
    }

    /// Segment lengths d1 … d8.
    pub fn lengths(&self) -> [f64; ARM_BONES] {
        std::array::from_fn(|k| self.links[k].length)
    }

    /// Joint positions of the last solve (or of the start before any).
    pub fn positions(&self) -> &[DVec3; ARM_POINTS] {
        &self.state.p
    }

    /// Joint positions of the starting pose.
    pub fn start_positions(&self) -> &[DVec3; ARM_POINTS] {
        &self.start.p
    }

    /// Local rotations of the chain's bones after the last solve.
    pub fn locals(&self) -> &[DQuat; ARM_BONES] {
        &self.state.local
    }

    /// Global rotations of the chain's bones after the last solve.
    pub fn globals(&self) -> &[DQuat; ARM_BONES] {
        &self.state.g
    }

    /// Dof angles (radians, in each bone's dof order; unused slots 0) after the last solve.
    pub fn angles(&self) -> &[[f64; 3]; ARM_BONES] {
        &self.state.angles
    }

    /// Dof angles of the starting pose.
    pub fn start_angles(&self) -> &[[f64; 3]; ARM_BONES] {
        &self.start.angles
    }

    /// Local rotations of the chain's bones in the starting pose.
    pub fn start_locals(&self) -> &[DQuat; ARM_BONES] {
        &self.start.local
    }

    /// Global rotations of the chain's bones in the starting pose.
    pub fn start_globals(&self) -> &[DQuat; ARM_BONES] {
        &self.start.g
    }

    /// The root's global rotation (fixed: the chain's root neither moves nor turns).
    pub fn root_rotation(&self) -> DQuat {
        self.root_g
    }

    /// The elbow angle (radius dof, radians) after the last solve.
    pub fn elbow_angle(&self) -> f64 {
        self.state.angles[RADIUS][0]
    }

    /// The ASF range of the elbow hinge, radians.
    pub fn elbow_limits(&self) -> (f64, f64) {
        (
            self.links[RADIUS].limit_lo[0],
            self.links[RADIUS].limit_hi[0],
        )
    }

    /// The range each solved dof is held to under `options`: the ASF limits (widened to
    /// include the start when `options.widen_limits_to_start`), the spine and clavicle
    /// narrowed to the start ± their caps. `(lo, hi)`, radians, `[bone][dof]`.
    pub fn ranges(&self, options: &IkOptions) -> ([[f64; 3]; ARM_BONES], [[f64; 3]; ARM_BONES]) {
        let start = self.start_for(options);
        let mut lo = [[0.0; 3]; ARM_BONES];
        let mut hi = [[0.0; 3]; ARM_BONES];
        for (k, link) in self.links.iter().enumerate() {
            let cap = if k < SPINE {
                options.spine_cap_deg.to_radians()
            } else if k == CLAVICLE {
                options.clavicle_cap_deg.to_radians()
            } else {
                f64::INFINITY
            };
            for i in 0..link.ndof {
                let s = start.angles[k][i];
                let (l, h) = (link.limit_lo[i].min(s), link.limit_hi[i].max(s));
                lo[k][i] = l.max(s - cap);
                hi[k][i] = h.min(s + cap);
            }
        }
        (lo, hi)
    }

    /// Whether the frame's pose has a solved dof outside its ASF limits.
    pub fn start_outside_limits(&self) -> bool {
        self.start_read.angles != self.start_clamped.angles
    }

    /// The humerus's cone (axis frame), if its limits give one.
    pub fn shoulder_cone(&self) -> Option<Cone> {
        self.cone
    }

    /// Direction of the humerus in its axis frame for dof angles `a` (what the cone bounds).
    pub fn humerus_axis_direction(&self, a: &[f64; 3]) -> DVec3 {
        let h = &self.links[HUMERUS];
        compose_dofs(h.dofs(), a) * (h.c_inv * h.dir)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{local_poses, parse_amc, parse_asf};

    fn walker_chain() -> ArmChain {
        let dir = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../public/clips");
        let read = |f: &str| std::fs::read_to_string(dir.join(f)).unwrap();
        let s = parse_asf("walker.asf", &read("walker.asf")).unwrap();
        let mut m = parse_amc("idle.amc", &read("idle.amc"), &s, 120.0).unwrap();
        m.frames = 1;
        m.values.truncate(m.channels);
        ArmChain::from_pose(&s, &local_poses(&s, &m), 0, Side::Left).unwrap()
    }

    #[test]
    fn elbow_for_distance_inverts_the_arm_length() {
        // Hand offset off the hinge plane included: for every elbow angle in range, the
        // shoulder–hand distance forward kinematics gives maps back to that angle (or to the
        // other root with the same distance).
        let chain = walker_chain();
        let (lo, hi) = (chain.lo[RADIUS][0], chain.hi[RADIUS][0]);
        let mut angles = [[0.0; 3]; ARM_SOLVED_BONES];
        angles.copy_from_slice(&chain.start.angles[..ARM_SOLVED_BONES]);
        for k in 0..=40 {
            let theta = lo + (hi - lo) * k as f64 / 40.0;
            angles[RADIUS][0] = theta;
            let p = chain.positions_for(&angles);
            let d = p[SHOULDER].distance(p[TIP]);
            let got = chain.elbow_for_distance(d, theta);
            angles[RADIUS][0] = got;
            let q = chain.positions_for(&angles);
            assert!(
                (q[SHOULDER].distance(q[TIP]) - d).abs() < 1e-9,
                "θ = {theta}"
            );
            assert!((got - theta).abs() < 1e-6, "θ = {theta}, got {got}");
        }
        // Out of reach either way: the angle of the longest (straight) or shortest arm.
        let length = |theta: f64| {
            let mut a = angles;
            a[RADIUS][0] = theta;
            let p = chain.positions_for(&a);
            p[SHOULDER].distance(p[TIP])
        };
        let grid: Vec<f64> = (0..=40).map(|k| lo + (hi - lo) * k as f64 / 40.0).collect();
        let far = length(chain.elbow_for_distance(10.0, 1.0));
        assert!(grid.iter().all(|&t| length(t) <= far + 1e-12));
        assert!(far.is_finite());
        assert_eq!(chain.elbow_for_distance(0.0, 1.0), hi);
    }
}
