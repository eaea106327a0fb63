//! Nonholonomic mechanical systems described as data: rigid bodies in the plane joined in a
//! tree by revolute joints (each with an optional torsional spring and viscous damper), knife
//! edges on the bodies, and an optional translating platform under them (free, or driven by one
//! of the platform laws of [`beanie`](super::beanie)). The Lagrange–d'Alembert engine of
//! [`dynamics`](crate::dynamics) derives the motion from the description; no formula is asked
//! of the user.
//!
//! **Coordinates**, in body order: a body that is no joint's child (a *root*) has the position
//! `(x, y)` of its frame's origin relative to the platform (or the ground) and its heading `θ`;
//! a joint's child has the joint angle `φ` (child heading = parent heading + `φ`). Then come
//! inert coordinates (when the engine size `N` is larger than the description needs: unit mass,
//! no force, at rest for ever), and last the platform's inertial position `(x_p, y_p)`.
//!
//! With `p_b(q)` the centre of mass of body `b` relative to the platform, `J_b = ∂p_b/∂q`, `ψ_b`
//! its heading (`e_b = ∂ψ_b/∂q`, constant), masses `m_b`, inertias `I_b` and platform mass `M`:
//!
//! ```text
//! T = Σ_b [½ m_b |J_b q̇ + v_p|² + ½ I_b (e_b · q̇)²] + ½ M |v_p|²,   V = Σ_j ½ k_j (φ_j − φ_j⁰)²
//! Q_j = −c_j φ̇_j (dampers)                 knife edge on b at r, rolling along β:  n · (J_r q̇) = 0
//! ```
//!
//! with `n = (−sin(ψ_b + β), cos(ψ_b + β))` the normal of the rolling direction and `J_r` the
//! Jacobian of the contact point (the wheel rolls on the platform). The velocity terms are
//! `c = Σ_b m_b J̃_bᵀ (q̇ᵀ ∇²p_b q̇)` (`J̃_b`: `J_b` with the platform's columns; the second
//! directional derivative by a second-order dual number); the constraint drift comes from automatic differentiation.
//!
//! **Momenta** (the paper's, for a knife edge on a root body `r`, over `r` and the bodies
//! jointed to it, with `d` the rolling direction and `v` inertial velocities):
//! `J_LT = Σ m_b v_b · d`, `J_RW = Σ [I_b ω_b + (p_b − r) × m_b v_b]` (about the contact
//! point), `J_X, J_Y` = the momentum of those bodies and the platform along `d` and its normal.
//! For the paper's beanie these are exactly [`Beanies::momenta`](super::beanie::Beanies::momenta).

// Indexing cannot panic here: body, joint and knife-edge indices are validated against the
// description at construction, coordinate indices against N, constraint indices against K.
#![allow(clippy::indexing_slicing)]

use super::beanie::{DriveLaw, Momenta, PlatformDrive, Request, Simulation, SimulationError, simulate_system};
use crate::Scalar;
use crate::dynamics::{ConstrainedLagrangian, ServoLaw};
use crate::param::{InvalidParameter, finite, non_negative, positive};
use nalgebra::{SMatrix, SVector};
use num_dual::Dual2_64;

/// A rigid body.
#[derive(Debug, Clone, PartialEq)]
pub struct RigidBody {
    /// A name (for coordinates and messages).
    pub name: String,
    /// Mass (positive).
    pub mass: f64,
    /// Moment of inertia about the centre of mass (non-negative).
    pub inertia: f64,
    /// The centre of mass in the body's frame.
    pub center_of_mass: [f64; 2],
}

/// A revolute joint between two bodies.
#[derive(Debug, Clone, PartialEq)]
pub struct RevoluteJoint {
    /// The parent body (index).
    pub parent: usize,
    /// The child body (index; it comes after its parent).
    pub child: usize,
    /// The joint's point in the parent's frame.
    pub at_parent: [f64; 2],
    /// The joint's point in the child's frame.
    pub at_child: [f64; 2],
    /// Torsional spring stiffness `k` (non-negative).
    pub stiffness: f64,
    /// The spring's rest angle.
    pub rest_angle: f64,
    /// Viscous damping coefficient `c` (non-negative; torque `−c φ̇`).
    pub damping: f64,
}

/// A knife edge (a wheel that cannot slip sideways).
#[derive(Debug, Clone, PartialEq)]
pub struct KnifeEdge {
    /// The body (index).
    pub body: usize,
    /// The contact point in the body's frame.
    pub point: [f64; 2],
    /// The rolling direction's angle to the body's x-axis (radians).
    pub angle: f64,
}

/// Why a mechanical description cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MechanicalError {
    /// A mass, inertia, stiffness, damping or position is out of range.
    #[error(transparent)]
    Parameter(#[from] InvalidParameter),
    /// A joint or knife edge names a body that does not exist.
    #[error("{what} names body {index} (0-based), but there are {bodies} bodies")]
    NoSuchBody {
        /// Which joint or knife edge.
        what: String,
        /// The index given.
        index: usize,
        /// The number of bodies.
        bodies: usize,
    },
    /// A joint's child comes before its parent, joins a body to itself, or is already a child.
    #[error("joint {joint} (0-based): {reason}")]
    Tree {
        /// The joint.
        joint: usize,
        /// What is wrong.
        reason: String,
    },
    /// The description needs more coordinates or constraints than the engine has.
    #[error(
        "the description needs {coordinates} coordinates and {constraints} knife edges; this engine has {max_coordinates} and {max_constraints}"
    )]
    Size {
        /// Coordinates needed.
        coordinates: usize,
        /// Knife edges given.
        constraints: usize,
        /// Coordinates available.
        max_coordinates: usize,
        /// Constraints available.
        max_constraints: usize,
    },
    /// There is nothing to simulate.
    #[error("a mechanical system needs at least one body")]
    NoBodies,
}

/// Where a body's frame comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Origin {
    /// A root: its `(x, y, θ)` at coordinates `index, index + 1, index + 2`.
    Root { index: usize },
    /// A joint's child: the joint and its angle's coordinate.
    Child { joint: usize, index: usize },
}

/// A mechanical system on `N` coordinates with `K` knife edges.
#[derive(Debug, Clone, PartialEq)]
pub struct Mechanical<const N: usize, const K: usize> {
    bodies: Vec<RigidBody>,
    joints: Vec<RevoluteJoint>,
    edges: Vec<KnifeEdge>,
    platform_mass: Option<f64>,
    origins: Vec<Origin>,
    /// The root body of each body.
    roots: Vec<usize>,
    /// Coordinates the bodies use (the rest up to the platform are inert).
    used: usize,
    /// Coordinate names.
    names: Vec<String>,
}

/// A body's frame at one configuration: origin, heading and the rotation centres on the way
/// from its root (for Jacobians).
#[derive(Debug, Clone)]
struct Frame<T> {
    origin: SVector<T, 2>,
    heading: T,
    sin: T,
    cos: T,
}

impl<const N: usize, const K: usize> Mechanical<N, K> {
    /// A system of `bodies`, `joints` and `knife_edges`, on a platform of mass `platform`
    /// (`None`: on fixed ground).
    ///
    /// ```
    /// use locomech::system::mechanical::{KnifeEdge, Mechanical, RigidBody};
    /// // the Chaplygin sleigh: one body, its knife edge 0.5 behind the centre of mass
    /// let body = RigidBody { name: "sleigh".into(), mass: 1.0, inertia: 0.2, center_of_mass: [0.0, 0.0] };
    /// let edge = KnifeEdge { body: 0, point: [-0.5, 0.0], angle: 0.0 };
    /// let sleigh = Mechanical::<3, 1>::new(vec![body], vec![], vec![edge], None).unwrap();
    /// assert_eq!(sleigh.coordinate_names(), ["sleigh.x", "sleigh.y", "sleigh.theta"]);
    /// ```
    ///
    /// # Errors
    /// [`MechanicalError`] for invalid values, joints or knife edges on bodies that do not
    /// exist, joints that do not form a tree with parents first, or more coordinates or knife
    /// edges than `N` and `K`.
    pub fn new(
        bodies: Vec<RigidBody>,
        joints: Vec<RevoluteJoint>,
        knife_edges: Vec<KnifeEdge>,
        platform: Option<f64>,
    ) -> Result<Self, MechanicalError> {
        if bodies.is_empty() {
            return Err(MechanicalError::NoBodies);
        }
        let nb = bodies.len();
        for b in &bodies {
            positive(&format!("{}.mass", b.name), b.mass)?;
            non_negative(&format!("{}.inertia", b.name), b.inertia)?;
            for v in b.center_of_mass {
                finite(&format!("{}.center_of_mass", b.name), v)?;
            }
        }
        let mut parent_of: Vec<Option<usize>> = vec![None; nb];
        for (j, joint) in joints.iter().enumerate() {
            for (what, index) in [("parent", joint.parent), ("child", joint.child)] {
                if index >= nb {
                    return Err(MechanicalError::NoSuchBody {
                        what: format!("joint {j} {what}"),
                        index,
                        bodies: nb,
                    });
                }
            }
            let tree = |reason: &str| MechanicalError::Tree {
                joint: j,
                reason: reason.to_string(),
            };
            if joint.child <= joint.parent {
                return Err(tree(if joint.child == joint.parent {
                    "it joins a body to itself"
                } else {
                    "its child must come after its parent in the list of bodies"
                }));
            }
            if parent_of[joint.child].is_some() {
                return Err(tree("its child is already the child of another joint"));
            }
            parent_of[joint.child] = Some(j);
            let name = format!("joint {j}");
            for v in joint.at_parent.iter().chain(&joint.at_child) {
                finite(&format!("{name} position"), *v)?;
            }
            non_negative(&format!("{name} stiffness"), joint.stiffness)?;
            finite(&format!("{name} rest angle"), joint.rest_angle)?;
            non_negative(&format!("{name} damping"), joint.damping)?;
        }
        for (k, e) in knife_edges.iter().enumerate() {
            if e.body >= nb {
                return Err(MechanicalError::NoSuchBody {
                    what: format!("knife edge {k}"),
                    index: e.body,
                    bodies: nb,
                });
            }
            for v in e.point {
                finite(&format!("knife edge {k} point"), v)?;
            }
            finite(&format!("knife edge {k} angle"), e.angle)?;
        }
        let mut origins = Vec::with_capacity(nb);
        let mut roots = Vec::with_capacity(nb);
        let mut names = Vec::new();
        let mut index = 0;
        for (b, body) in bodies.iter().enumerate() {
            match parent_of[b] {
                None => {
                    origins.push(Origin::Root { index });
                    roots.push(b);
                    names.extend(["x", "y", "theta"].map(|c| format!("{}.{c}", body.name)));
                    index += 3;
                }
                Some(joint) => {
                    origins.push(Origin::Child { joint, index });
                    roots.push(roots[joints[joint].parent]);
                    names.push(format!("{}.phi", body.name));
                    index += 1;
                }
            }
        }
        let needed = index + if platform.is_some() { 2 } else { 0 };
        if needed > N || knife_edges.len() != K {
            return Err(MechanicalError::Size {
                coordinates: needed,
                constraints: knife_edges.len(),
                max_coordinates: N,
                max_constraints: K,
            });
        }
        if let Some(m) = platform {
            positive("platform mass", m)?;
        }
        Ok(Self {
            bodies,
            joints,
            edges: knife_edges,
            platform_mass: platform,
            origins,
            roots,
            used: index,
            names,
        })
    }

    /// The bodies.
    pub fn bodies(&self) -> &[RigidBody] {
        &self.bodies
    }

    /// The joints.
    pub fn joints(&self) -> &[RevoluteJoint] {
        &self.joints
    }

    /// The knife edges.
    pub fn knife_edges(&self) -> &[KnifeEdge] {
        &self.edges
    }

    /// The platform's mass (`None` on fixed ground).
    pub fn platform_mass(&self) -> Option<f64> {
        self.platform_mass
    }

    /// The names of the coordinates the description uses (`body.x`, `body.y`, `body.theta` for
    /// roots, `body.phi` for joints' children, then `xp`, `yp` with a platform); the inert
    /// coordinates of a larger engine are left out.
    pub fn coordinate_names(&self) -> Vec<String> {
        let mut n = self.names.clone();
        if self.platform_mass.is_some() {
            n.extend(["xp".to_string(), "yp".to_string()]);
        }
        n
    }

    /// The engine indices of the coordinates [`Self::coordinate_names`] lists.
    pub fn coordinate_indices(&self) -> Vec<usize> {
        let mut v: Vec<usize> = (0..self.used).collect();
        if self.platform_mass.is_some() {
            v.extend([N - 2, N - 1]);
        }
        v
    }

    /// The index of the platform's `x_p` (`None` on fixed ground).
    pub fn platform_index(&self) -> Option<usize> {
        self.platform_mass.map(|_| N - 2)
    }

    /// The coordinate of a root body's heading (`None` for a joint's child).
    pub fn heading_index(&self, body: usize) -> Option<usize> {
        match self.origins.get(body)? {
            Origin::Root { index } => Some(index + 2),
            Origin::Child { .. } => None,
        }
    }

    /// The knife edges whose momenta are defined (those on root bodies), in order.
    pub fn momentum_edges(&self) -> Vec<usize> {
        (0..self.edges.len())
            .filter(|k| matches!(self.origins[self.edges[*k].body], Origin::Root { .. }))
            .collect()
    }

    /// The body frames at `q`, in body order.
    fn frames<T: Scalar>(&self, q: &SVector<T, N>) -> Vec<Frame<T>> {
        let mut out: Vec<Frame<T>> = Vec::with_capacity(self.bodies.len());
        for origin in &self.origins {
            let f = match *origin {
                Origin::Root { index } => {
                    let heading = q[index + 2];
                    let (sin, cos) = heading.sincos();
                    Frame {
                        origin: SVector::<T, 2>::new(q[index], q[index + 1]),
                        heading,
                        sin,
                        cos,
                    }
                }
                Origin::Child { joint, index } => {
                    let j = &self.joints[joint];
                    let p = &out[j.parent];
                    let at = point(p, j.at_parent);
                    let heading = p.heading + q[index];
                    let (sin, cos) = heading.sincos();
                    let f = Frame {
                        origin: SVector::zeros(),
                        heading,
                        sin,
                        cos,
                    };
                    // origin = joint point − R(ψ_child) at_child
                    let off = point(&f, j.at_child);
                    Frame { origin: at - off, ..f }
                }
            };
            out.push(f);
        }
        out
    }

    /// `J = ∂r/∂q` of a point `r` (relative to the platform) of body `b`, given the frames:
    /// columns of the root's `x, y`, then `perp(r − c)` for each rotation on the way (the root's
    /// heading about its origin, each joint about its point). Platform columns are zero.
    fn point_jacobian<T: Scalar>(&self, frames: &[Frame<T>], b: usize, r: &SVector<T, 2>) -> SMatrix<T, 2, N> {
        let mut jac = SMatrix::<T, 2, N>::zeros();
        let mut body = b;
        loop {
            match self.origins[body] {
                Origin::Root { index } => {
                    jac[(0, index)] = T::one();
                    jac[(1, index + 1)] = T::one();
                    let d = r - frames[body].origin;
                    jac[(0, index + 2)] = -d[1];
                    jac[(1, index + 2)] = d[0];
                    return jac;
                }
                Origin::Child { joint, index } => {
                    let j = &self.joints[joint];
                    let c = point(&frames[j.parent], j.at_parent);
                    let d = r - c;
                    jac[(0, index)] = -d[1];
                    jac[(1, index)] = d[0];
                    body = j.parent;
                }
            }
        }
    }

    /// `∂ψ_b/∂q`: one on the root's heading and every joint on the way.
    fn heading_gradient(&self, b: usize) -> SVector<f64, N> {
        let mut e = SVector::<f64, N>::zeros();
        let mut body = b;
        loop {
            match self.origins[body] {
                Origin::Root { index } => {
                    e[index + 2] = 1.0;
                    return e;
                }
                Origin::Child { joint, index } => {
                    e[index] = 1.0;
                    body = self.joints[joint].parent;
                }
            }
        }
    }

    /// The inertial velocities of the centres of mass and the angular velocities of the bodies.
    fn body_velocities(
        &self,
        q: &SVector<f64, N>,
        q_dot: &SVector<f64, N>,
    ) -> (Vec<Frame<f64>>, Vec<SVector<f64, 2>>, Vec<f64>) {
        let frames = self.frames(q);
        let vp = match self.platform_index() {
            Some(p) => SVector::<f64, 2>::new(q_dot[p], q_dot[p + 1]),
            None => SVector::zeros(),
        };
        let mut v = Vec::with_capacity(self.bodies.len());
        let mut w = Vec::with_capacity(self.bodies.len());
        for (b, body) in self.bodies.iter().enumerate() {
            let c = point(&frames[b], body.center_of_mass);
            v.push(self.point_jacobian(&frames, b, &c) * q_dot + vp);
            w.push(self.heading_gradient(b).dot(q_dot));
        }
        (frames, v, w)
    }

    /// The paper's nonholonomic momenta of knife edge `k` (on a root body), `None` for a knife
    /// edge that does not exist or is on a joint's child.
    pub fn momenta(&self, k: usize, q: &SVector<f64, N>, q_dot: &SVector<f64, N>) -> Option<Momenta> {
        let edge = self.edges.get(k)?;
        if !matches!(self.origins[edge.body], Origin::Root { .. }) {
            return None;
        }
        let root = edge.body;
        let (frames, v, w) = self.body_velocities(q, q_dot);
        let f = &frames[root];
        let (s, c) = crate::scalar::sin_cos(f.heading + edge.angle);
        let d = SVector::<f64, 2>::new(c, s);
        let n = SVector::<f64, 2>::new(-s, c);
        let contact = point(f, edge.point);
        let mut p = SVector::<f64, 2>::zeros();
        let mut l = 0.0;
        for (b, body) in self.bodies.iter().enumerate() {
            if self.roots[b] != root {
                continue;
            }
            let mv = v[b] * body.mass;
            let r = point(&frames[b], body.center_of_mass) - contact;
            p += mv;
            l += body.inertia * w[b] + r[0] * mv[1] - r[1] * mv[0];
        }
        let total = match (self.platform_index(), self.platform_mass) {
            (Some(i), Some(m)) => p + SVector::<f64, 2>::new(q_dot[i], q_dot[i + 1]) * m,
            _ => p,
        };
        Some(Momenta {
            j_lt: p.dot(&d),
            j_rw: l,
            j_x: total.dot(&d),
            j_y: total.dot(&n),
        })
    }

    /// Total linear momentum of the bodies and the platform (inertial frame).
    pub fn linear_momentum(&self, q: &SVector<f64, N>, q_dot: &SVector<f64, N>) -> [f64; 2] {
        let (_, v, _) = self.body_velocities(q, q_dot);
        let mut p = self
            .bodies
            .iter()
            .zip(&v)
            .fold(SVector::<f64, 2>::zeros(), |acc, (b, v)| acc + v * b.mass);
        if let (Some(i), Some(m)) = (self.platform_index(), self.platform_mass) {
            p += SVector::<f64, 2>::new(q_dot[i], q_dot[i + 1]) * m;
        }
        [p[0], p[1]]
    }

    /// The power the dampers dissipate, `Σ c_j φ̇_j²`.
    pub fn dissipation(&self, q_dot: &SVector<f64, N>) -> f64 {
        self.joints
            .iter()
            .zip(&self.origins_of_joints())
            .map(|(j, &i)| j.damping * q_dot[i] * q_dot[i])
            .sum()
    }

    /// The angle coordinate of each joint.
    fn origins_of_joints(&self) -> Vec<usize> {
        let mut out = vec![0; self.joints.len()];
        for o in &self.origins {
            if let Origin::Child { joint, index } = *o {
                out[joint] = index;
            }
        }
        out
    }

    /// A platform law whose heading follows root body `leader`.
    ///
    /// # Errors
    /// [`InvalidParameter`] without a platform, for a leader that is not a root body, or for a
    /// bad amplitude or frequency.
    pub fn drive(
        &self,
        law: DriveLaw,
        amplitude: f64,
        omega: f64,
        leader: usize,
    ) -> Result<MechanicalDrive<N>, InvalidParameter> {
        if self.platform_mass.is_none() {
            return Err(InvalidParameter::new(
                "platform",
                f64::NAN,
                "is absent: a system on fixed ground has no platform to drive",
            ));
        }
        let heading = self.heading_index(leader).ok_or_else(|| {
            InvalidParameter::new(
                "leader",
                leader as f64,
                "is not a body whose heading is a coordinate (a root body)",
            )
        })?;
        Ok(MechanicalDrive {
            drive: PlatformDrive::<1>::new(law, amplitude, omega, 0)?,
            heading,
        })
    }
}

/// The point `r` of a body's frame (relative to the platform).
fn point<T: Scalar>(f: &Frame<T>, r: [f64; 2]) -> SVector<T, 2> {
    SVector::<T, 2>::new(
        f.origin[0] + f.cos * r[0] - f.sin * r[1],
        f.origin[1] + f.sin * r[0] + f.cos * r[1],
    )
}

impl<const N: usize, const K: usize> ConstrainedLagrangian<N, K> for Mechanical<N, K> {
    fn mass_matrix<T: Scalar>(&self, q: &SVector<T, N>) -> SMatrix<T, N, N> {
        let frames = self.frames(q);
        let mut m = SMatrix::<T, N, N>::zeros();
        let platform = self.platform_index();
        for (b, body) in self.bodies.iter().enumerate() {
            let c = point(&frames[b], body.center_of_mass);
            let mut jac = self.point_jacobian(&frames, b, &c);
            if let Some(p) = platform {
                jac[(0, p)] = T::one();
                jac[(1, p + 1)] = T::one();
            }
            m += (jac.transpose() * jac).map(|v| v * body.mass);
            let e = self.heading_gradient(b);
            m += (e * e.transpose()).map(|v| T::cst(v * body.inertia));
        }
        if let (Some(p), Some(mass)) = (platform, self.platform_mass) {
            m[(p, p)] += T::cst(mass);
            m[(p + 1, p + 1)] += T::cst(mass);
        }
        for i in self.used..platform.unwrap_or(N) {
            m[(i, i)] = T::one();
        }
        m
    }

    fn potential<T: Scalar>(&self, q: &SVector<T, N>) -> T {
        self.joints
            .iter()
            .zip(self.origins_of_joints())
            .fold(T::zero(), |acc, (j, i)| {
                let d = q[i] - T::cst(j.rest_angle);
                acc + d * d * (0.5 * j.stiffness)
            })
    }

    fn constraints<T: Scalar>(&self, q: &SVector<T, N>) -> SMatrix<T, K, N> {
        let frames = self.frames(q);
        let mut w = SMatrix::<T, K, N>::zeros();
        for (k, e) in self.edges.iter().enumerate() {
            let f = &frames[e.body];
            let r = point(f, e.point);
            let (s, c) = (f.heading + T::cst(e.angle)).sincos();
            let jac = self.point_jacobian(&frames, e.body, &r);
            for i in 0..N {
                w[(k, i)] = -s * jac[(0, i)] + c * jac[(1, i)];
            }
        }
        w
    }

    fn potential_gradient(&self, q: &SVector<f64, N>) -> SVector<f64, N> {
        let mut g = SVector::<f64, N>::zeros();
        for (j, i) in self.joints.iter().zip(self.origins_of_joints()) {
            g[i] += j.stiffness * (q[i] - j.rest_angle);
        }
        g
    }

    /// `Σ_b m_b J_bᵀ (q̇ᵀ ∇²p_b q̇)` with `J_b` including the platform's columns: the second
    /// directional derivative of each centre of mass along `q̇` by one second-order dual
    /// evaluation (the rotational terms vanish: the heading gradients are constant).
    fn velocity_terms(&self, q: &SVector<f64, N>, q_dot: &SVector<f64, N>) -> SVector<f64, N> {
        let qd: SVector<Dual2_64, N> = SVector::from_fn(|i, _| Dual2_64::new(q[i], q_dot[i], 0.0));
        let frames2 = self.frames(&qd);
        let frames = self.frames(q);
        let platform = self.platform_index();
        let mut c = SVector::<f64, N>::zeros();
        for (b, body) in self.bodies.iter().enumerate() {
            let p2 = point(&frames2[b], body.center_of_mass);
            // d²/ds² p(q + s q̇) at s = 0 is the dual's second part times 2! / 2! (Dual2: v2 = f'')
            let acc = SVector::<f64, 2>::new(p2[0].v2, p2[1].v2);
            let r = point(&frames[b], body.center_of_mass);
            let mut jac = self.point_jacobian(&frames, b, &r);
            if let Some(p) = platform {
                jac[(0, p)] = 1.0;
                jac[(1, p + 1)] = 1.0;
            }
            c += jac.transpose() * acc * body.mass;
        }
        c
    }

    fn generalized_force(&self, _q: &SVector<f64, N>, q_dot: &SVector<f64, N>) -> Option<SVector<f64, N>> {
        if self.joints.iter().all(|j| j.damping == 0.0) {
            return None;
        }
        let mut f = SVector::<f64, N>::zeros();
        for (j, i) in self.joints.iter().zip(self.origins_of_joints()) {
            f[i] -= j.damping * q_dot[i];
        }
        Some(f)
    }
}

/// A platform law for a [`Mechanical`] system of `N` coordinates, its heading taken from a
/// root body (built by [`Mechanical::drive`], so the heading is one of the `N` coordinates).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MechanicalDrive<const N: usize> {
    drive: PlatformDrive<1>,
    heading: usize,
}

impl<const N: usize> MechanicalDrive<N> {
    /// The law.
    pub fn law(&self) -> &PlatformDrive<1> {
        &self.drive
    }
}

impl<const N: usize> ServoLaw<N, 2> for MechanicalDrive<N> {
    fn velocities(&self, t: f64, q: &SVector<f64, N>, q_dot: &SVector<f64, N>) -> SVector<f64, 2> {
        self.drive.kinematics_at(self.heading, t, q, q_dot).0
    }

    fn accelerations(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        q_dot: &SVector<f64, N>,
    ) -> (SMatrix<f64, 2, N>, SVector<f64, 2>) {
        let (_, j, g) = self.drive.kinematics_at(self.heading, t, q, q_dot);
        (j, g)
    }

    fn motion(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        q_dot: &SVector<f64, N>,
    ) -> (SVector<f64, 2>, SMatrix<f64, 2, N>, SVector<f64, 2>) {
        self.drive.kinematics_at(self.heading, t, q, q_dot)
    }

    fn positions(&self, t: f64, q: &SVector<f64, N>) -> Option<SVector<f64, 2>> {
        self.drive.positions_at(self.heading, t, q)
    }
}

/// Simulates a mechanical system, on a free platform (or fixed ground) when `drive` is `None`.
/// Each sample's momenta are those of [`Mechanical::momentum_edges`], in order. The sizes:
/// `DF = N + K` and `DD = N − 2 + K` (free and driven KKT systems), `S = 2N` (state).
///
/// ```
/// use locomech::system::mechanical::{KnifeEdge, Mechanical, RigidBody, simulate};
/// use locomech::system::beanie::Request;
/// use nalgebra::SVector;
/// let body = RigidBody { name: "sleigh".into(), mass: 1.0, inertia: 0.2, center_of_mass: [0.0, 0.0] };
/// let edge = KnifeEdge { body: 0, point: [-0.5, 0.0], angle: 0.0 };
/// let sleigh = Mechanical::<3, 1>::new(vec![body], vec![], vec![edge], None).unwrap();
/// // moving forward and turning: sideways velocity a θ̇ at θ = 0
/// let q_dot0 = SVector::<f64, 3>::new(1.0, 0.5 * 0.8, 0.8);
/// let req = Request { q0: SVector::zeros(), q_dot0, t_end: 10.0, times: vec![0.0, 10.0], ode: Default::default() };
/// let out = simulate::<3, 1, 4, 2, 6>(&sleigh, None, &req, &mut |_| {}).unwrap();
/// assert!((out.samples[1].energy - out.samples[0].energy).abs() < 1e-9);
/// ```
///
/// # Errors
/// [`SimulationError`] as for [`beanie::simulate`](super::beanie::simulate), with
/// [`SimulationError::KnifeEdgeViolation`] for an initial velocity off a knife edge.
pub fn simulate<const N: usize, const K: usize, const DF: usize, const DD: usize, const S: usize>(
    sys: &Mechanical<N, K>,
    drive: Option<&MechanicalDrive<N>>,
    req: &Request<N>,
    progress: &mut dyn FnMut(f64),
) -> Result<Simulation, SimulationError> {
    let edges = sys.momentum_edges();
    simulate_system::<_, _, K, N, DF, DD, S>(
        sys,
        drive,
        req,
        progress,
        &|q, qd| edges.iter().filter_map(|&k| sys.momenta(k, q, qd)).collect(),
        &|k, residual| SimulationError::KnifeEdgeViolation {
            edge: k + 1,
            body: sys
                .edges
                .get(k)
                .and_then(|e| sys.bodies.get(e.body))
                .map_or_else(String::new, |b| b.name.clone()),
            residual,
        },
    )
}
