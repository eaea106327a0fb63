//! Kinematic wheeled chains: `n` links joined end to end by revolute joints, some carrying a
//! knife-edge wheel ("wheeled snakes"; the paper's robot has three links with a wheel at each
//! link's centre).
//!
//! Links `i = 1 … n` of lengths `R_i` are joined at their ends. Shape `b = (α1 … α_{n−1})`: the
//! relative joint angles, `ψ_{i+1} = ψ_i + α_i` for the link headings. A wheel sits on a link
//! at a distance `s` from the link's centre along it and rolls at an angle `β` to the link; it
//! forbids the velocity of its contact point across its rolling direction. The fiber is the
//! pose of the body frame: by default the paper's frame ([`BodyFrame::Link1`]: centre of link 1,
//! x-axis along link 1 towards link 2), or the centre of any link at an offset along it, or the
//! chain's centre of mass with its mean heading.
//!
//! The wheels give the reduced Pfaffian form `ω_ξ ξ + ω_b ḃ = 0` implemented here (three wheels
//! are needed for an SE(2) fiber, and a chain with any other number is an error); the local
//! connection, its exact derivatives and its singular set follow from the generic engine in
//! [`connection::pfaffian`](crate::connection::pfaffian). For the paper's robot the connection is
//! singular where the three wheel axles meet in a point or are parallel: `α1 = α2` for equal
//! links, and `α_i = ±π`.

// Indexing cannot panic here: link and joint indices run below the validated link count
// (n = NB + 1 ≤ MAX_LINKS) and the fixed 2-, 3- and NB-dimensional vectors and matrices.
#![allow(clippy::indexing_slicing)]

use crate::Scalar;
use crate::connection::PfaffianSystem;
use crate::connection::optimal::{FrameFit, FrameFitError, Region, minimum_perturbation};
use crate::connection::pfaffian::change_frame;
use crate::param::{finite, positive};
use crate::system::chain::{ChainGeometry, perp, times};
use crate::system::{Body, RigidBodies};
use nalgebra::{SMatrix, SVector};

pub use crate::system::chain::{BodyFrame, ChainError, MAX_LINKS};

/// A knife-edge wheel on a link.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wheel {
    /// Distance of the contact point from the link's centre, along the link towards its far end
    /// (length units).
    pub position: f64,
    /// Angle of the rolling direction to the link (radians; 0 rolls along the link).
    pub angle: f64,
}

impl Wheel {
    /// The paper's wheel: at the link's centre, rolling along the link.
    pub const CENTRED: Wheel = Wheel {
        position: 0.0,
        angle: 0.0,
    };
}

/// One link of a chain.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Link {
    /// Length `R`.
    pub length: f64,
    /// Its wheel, if it has one.
    pub wheel: Option<Wheel>,
}

/// A kinematic wheeled chain with `NB + 1` links (`NB` joints).
///
/// ```
/// use locomech::system::wheeled_chain::{BodyFrame, Link, Wheel, WheeledChain};
/// let snake = WheeledChain::new([1.0, 1.5, 1.0], BodyFrame::Link1).unwrap();
/// assert_eq!(snake.lengths(), [1.0, 1.5, 1.0]);
/// assert!(WheeledChain::three_link(-1.0, BodyFrame::Link1).is_err());
/// // four links, wheels on three of them
/// let wheeled = Link { length: 1.0, wheel: Some(Wheel::CENTRED) };
/// let bare = Link { length: 1.0, wheel: None };
/// let four = WheeledChain::<3>::from_links(vec![wheeled, bare, wheeled, wheeled], BodyFrame::Link1).unwrap();
/// assert_eq!(four.links().len(), 4);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct WheeledChain<const NB: usize = 2> {
    links: Vec<Link>,
    /// Lengths and body frame; its length scale `L` (the longest link) is the unit of the
    /// constraints.
    geometry: ChainGeometry<NB>,
    /// `(cos β, sin β)` of each wheel's rolling direction, precomputed.
    wheel_directions: Vec<[f64; 2]>,
}

impl WheeledChain<2> {
    /// A three-link chain with link lengths `[R1, R2, R3]`, a wheel at each link's centre.
    ///
    /// # Errors
    /// [`ChainError`] for a link length that is not finite and positive, or a frame the chain
    /// does not admit.
    pub fn new(lengths: [f64; 3], frame: BodyFrame) -> Result<Self, ChainError> {
        let links = lengths
            .iter()
            .map(|&length| Link {
                length,
                wheel: Some(Wheel::CENTRED),
            })
            .collect();
        Self::from_links(links, frame)
    }

    /// The paper's robot: three links of length `R`.
    ///
    /// # Errors
    /// [`ChainError`] for a link length that is not finite and positive.
    pub fn three_link(r: f64, frame: BodyFrame) -> Result<Self, ChainError> {
        positive("R", r)?;
        Self::new([r; 3], frame)
    }
}

impl<const NB: usize> WheeledChain<NB> {
    /// A chain from its links (`NB + 1` of them, exactly three with a wheel) and body frame.
    ///
    /// # Errors
    /// [`ChainError`] for a wrong number of links or wheels, invalid lengths, positions, angles
    /// or masses, a frame on a link that does not exist, or wheels whose constraints are
    /// dependent everywhere.
    pub fn from_links(links: Vec<Link>, frame: BodyFrame) -> Result<Self, ChainError> {
        let n = links.len();
        if !(2..=MAX_LINKS).contains(&n) || n != NB + 1 {
            return Err(ChainError::Links {
                links: n,
                expected: (NB < MAX_LINKS).then_some(NB + 1),
            });
        }
        for (i, l) in links.iter().enumerate() {
            positive(&format!("R{}", i + 1), l.length)?;
            if let Some(w) = l.wheel {
                finite(&format!("wheel position on link {}", i + 1), w.position)?;
                finite(&format!("wheel angle on link {}", i + 1), w.angle)?;
            }
        }
        let wheels = links.iter().filter(|l| l.wheel.is_some()).count();
        if wheels > 3 {
            return Err(ChainError::OverConstrained { wheels, links: n });
        }
        if wheels < 3 {
            return Err(ChainError::UnderConstrained { wheels, links: n });
        }
        let geometry = ChainGeometry::new(links.iter().map(|l| l.length).collect(), frame)?;
        let wheel_directions = links
            .iter()
            .filter_map(|l| l.wheel)
            .map(|w| {
                let (s, c) = crate::scalar::sin_cos(w.angle);
                [c, s]
            })
            .collect();
        let chain = Self {
            links,
            geometry,
            wheel_directions,
        };
        // Dependent constraints everywhere (a singular chain) cannot be driven at all.
        let probe = |k: usize| SVector::<f64, NB>::from_fn(|j, _| 0.37 + 0.61 * ((k * NB + j) as f64).sin());
        if (0..8).all(|k| {
            let (wx, _) = chain.pfaffian(&probe(k));
            let norms: f64 = (0..3).map(|r| wx.row(r).norm()).product();
            norms == 0.0 || (wx.determinant() / norms).abs() < 1e-9
        }) {
            return Err(ChainError::Dependent);
        }
        Ok(chain)
    }

    /// The links.
    pub fn links(&self) -> &[Link] {
        &self.links
    }

    /// Link lengths.
    pub fn lengths(&self) -> Vec<f64> {
        self.links.iter().map(|l| l.length).collect()
    }

    /// The body frame.
    pub fn frame(&self) -> &BodyFrame {
        self.geometry.frame()
    }

    /// The lengths and body frame.
    pub fn geometry(&self) -> &ChainGeometry<NB> {
        &self.geometry
    }

    /// The chain in its minimum-perturbation frame over `region` (polynomial `degree`), with the
    /// fit's figures: the frame that makes `∫‖A‖²` over the region smallest (translation in
    /// units of the longest link), relative to the link-1 frame.
    ///
    /// # Errors
    /// [`FrameFitError`] for a bad region or degree, or a region too close to the singular set.
    pub fn minimum_perturbation(&self, region: &Region<NB>, degree: usize) -> Result<(Self, FrameFit), FrameFitError> {
        let base = Self::from_links(self.links.clone(), BodyFrame::Link1)
            .map_err(|e| FrameFitError::Region { reason: e.to_string() })?;
        let fit = minimum_perturbation(&base, region, degree, self.geometry.scale())?;
        let chain = Self::from_links(self.links.clone(), BodyFrame::Polynomial(fit.frame.clone()))
            .map_err(|e| FrameFitError::Region { reason: e.to_string() })?;
        Ok((chain, fit))
    }

    /// The same chain with another body frame.
    ///
    /// # Errors
    /// [`ChainError`] for a frame the chain does not admit.
    pub fn with_frame(&self, frame: BodyFrame) -> Result<Self, ChainError> {
        Self::from_links(self.links.clone(), frame)
    }

    /// The Pfaffian rows in the link-1 frame, in units of the longest link, without shape
    /// derivatives of the link positions: a wheel's row needs only `∂P/∂α_j = perp(P − J_j)`
    /// for the joints `J_j` before its link, so `n · ∂P/∂α_j = e · (P − J_j)`.
    #[inline(always)]
    fn pfaffian_in_link1<T: Scalar>(&self, b: &SVector<T, NB>) -> (SMatrix<T, 3, 3>, SMatrix<T, 3, NB>) {
        let unit = 1.0 / self.geometry.scale();
        let halves = self.geometry.halves();
        let mut wx = SMatrix::<T, 3, 3>::zeros();
        let mut wb = SMatrix::<T, 3, NB>::zeros();
        let mut u = SVector::<T, 2>::new(T::one(), T::zero());
        let mut p = SVector::<T, 2>::zeros();
        let mut joints = [SVector::<T, 2>::zeros(); MAX_LINKS];
        let mut row = 0;
        for (i, link) in self.links.iter().enumerate() {
            if i > 0 {
                // u_i = u_{i−1} rotated by α_i (complex multiplication); the joint at the end of
                // link i − 1, then the centre of link i
                let (sn, cs) = b[i - 1].sincos();
                let prev = u;
                u = SVector::<T, 2>::new(prev[0] * cs - prev[1] * sn, prev[0] * sn + prev[1] * cs);
                let joint = p + times(&prev, halves[i - 1]);
                joints[i - 1] = joint;
                p = joint + times(&u, halves[i]);
            }
            let Some(wheel) = link.wheel else { continue };
            let [cb, sb] = self.wheel_directions[row];
            let e = if sb == 0.0 && cb == 1.0 {
                u
            } else {
                SVector::<T, 2>::new(u[0] * cb - u[1] * sb, u[0] * sb + u[1] * cb)
            };
            let contact = if wheel.position == 0.0 {
                p
            } else {
                p + times(&u, wheel.position * unit)
            };
            wx[(row, 0)] = -e[1];
            wx[(row, 1)] = e[0];
            wx[(row, 2)] = e.dot(&contact);
            for (j, joint) in joints.iter().enumerate().take(i.min(NB)) {
                wb[(row, j)] = e.dot(&(contact - joint));
            }
            row += 1;
        }
        (wx, wb)
    }

    /// The links' centres and headings in the body frame, with their shape derivatives.
    pub fn bodies_in_frame<T: Scalar>(&self, b: &SVector<T, NB>) -> Vec<Body<T, NB>> {
        let mut out = Vec::with_capacity(self.links.len());
        self.geometry.each_body(b, |_, body| out.push(body));
        out
    }
}

macro_rules! chain_bodies {
    ($($nb:literal => $nk:literal),*) => {$(
        impl RigidBodies<$nk, $nb> for WheeledChain<$nb> {
            /// The links, with their masses at the link centres.
            fn bodies<T: Scalar>(&self, b: &SVector<T, $nb>) -> [Body<T, $nb>; $nk] {
                let mut out = [Body::zeros(); $nk];
                self.geometry.each_body(b, |i, body| out[i] = body);
                out
            }
        }
    )*};
}

chain_bodies!(1 => 2, 2 => 3, 3 => 4, 4 => 5, 5 => 6);

impl<const NB: usize> PfaffianSystem<NB> for WheeledChain<NB> {
    /// Row `w` (one per wheel, on link `i` at distance `s` from its centre, rolling along
    /// `e = Rot(β) u_i`): the contact point `P = p_i + s u_i` has no velocity along
    /// `n = perp(e)`, i.e. `n · (ξ_lin + ξθ perp(P) + ∂P/∂b ḃ) = 0`, which is
    /// `[−e_y, e_x, e · P | n · ∂P/∂b]` (since `n · perp(v) = e · v`). Written in the link-1 frame
    /// and moved to the chosen body frame by
    /// [`crate::connection::pfaffian::change_frame`].
    #[inline]
    fn pfaffian<T: Scalar>(&self, b: &SVector<T, NB>) -> (SMatrix<T, 3, 3>, SMatrix<T, 3, NB>) {
        if self.geometry.is_link1_frame() {
            return self.pfaffian_in_link1(b);
        }
        let unit = 1.0 / self.geometry.scale();
        let mut wx = SMatrix::<T, 3, 3>::zeros();
        let mut wb = SMatrix::<T, 3, NB>::zeros();
        let mut row = 0;
        let frame = self.geometry.walk_to_frame(b, unit, |i, st| {
            let Some(wheel) = self.links[i].wheel else { return };
            let [cb, sb] = self.wheel_directions[row];
            let u = st.u;
            // the rolling direction e = Rot(β) u and its normal n
            let e = if sb == 0.0 && cb == 1.0 {
                u
            } else {
                SVector::<T, 2>::new(u[0] * cb - u[1] * sb, u[0] * sb + u[1] * cb)
            };
            let n = perp(&e);
            wx[(row, 0)] = n[0];
            wx[(row, 1)] = n[1];
            if wheel.position == 0.0 {
                wx[(row, 2)] = e.dot(&st.p);
                // ∂p_i/∂α_j = 0 for joints at or after link i
                for j in 0..NB.min(i) {
                    wb[(row, j)] = n.dot(&st.dp.column(j));
                }
            } else {
                let s = wheel.position * unit;
                wx[(row, 2)] = e.dot(&(st.p + times(&u, s)));
                let pu = times(&perp(&u), s);
                for j in 0..NB.min(i) {
                    wb[(row, j)] = n.dot(&(st.dp.column(j) + pu));
                }
            }
            row += 1;
        });
        match frame {
            None => (wx, wb),
            Some((h, jh)) => change_frame(&wx, &wb, &h, &jh),
        }
    }

    /// Closed forms in the link-1 frame (other frames push dual numbers through
    /// [`Self::pfaffian`]). With the suffix sums `T(t) = Σ_{m > t} w_m u_m` of the contact
    /// point `P = Σ_m w_m u_m` (so `∂P/∂α_j = perp(T(j))`, `∂²P/∂α_j∂α_k = −T(max(j, k))`) and
    /// `∂e/∂α_k = n`, `∂n/∂α_k = −e` for joints before the wheel's link:
    /// `∂(e·P)/∂α_k = n·P − n·T(k)`, `∂(e·T(j))/∂α_k = n·T(j) − n·T(max(j, k))`.
    #[inline(always)]
    fn pfaffian_derivatives(&self, b: &SVector<f64, NB>) -> crate::connection::pfaffian::PfaffianDerivatives<NB> {
        if !self.geometry.is_link1_frame() {
            return crate::connection::pfaffian::pfaffian_derivatives_by_duals(self, b);
        }
        let unit = 1.0 / self.geometry.scale();
        let mut out = crate::connection::pfaffian::PfaffianDerivatives {
            wx: SMatrix::zeros(),
            wb: SMatrix::zeros(),
            dwx: [SMatrix::zeros(); NB],
            dwb: [SMatrix::zeros(); NB],
        };
        let mut u = SVector::<f64, 2>::new(1.0, 0.0);
        let mut p = SVector::<f64, 2>::zeros();
        let mut suffix = [SVector::<f64, 2>::zeros(); NB];
        let mut row = 0;
        for i in 0..=NB {
            if i > 0 {
                let (sn, cs) = crate::scalar::sin_cos(b[i - 1]);
                let prev = u;
                u = SVector::<f64, 2>::new(prev[0] * cs - prev[1] * sn, prev[0] * sn + prev[1] * cs);
                let (h0, h1) = (0.5 * self.links[i - 1].length * unit, 0.5 * self.links[i].length * unit);
                p += prev * h0 + u * h1;
                for (t, st) in suffix.iter_mut().enumerate().take(i) {
                    if t + 1 < i {
                        *st += prev * h0;
                    }
                    *st += u * h1;
                }
            }
            let Some(wheel) = self.links[i].wheel else { continue };
            let [cb, sb] = self.wheel_directions[row];
            let e = SVector::<f64, 2>::new(u[0] * cb - u[1] * sb, u[0] * sb + u[1] * cb);
            let n = perp(&e);
            let s = wheel.position * unit;
            let pos = p + u * s;
            let t: [SVector<f64, 2>; NB] = std::array::from_fn(|t| if t < i { suffix[t] + u * s } else { suffix[t] });
            let nt: [f64; NB] = std::array::from_fn(|j| n.dot(&t[j]));
            out.wx[(row, 0)] = n[0];
            out.wx[(row, 1)] = n[1];
            out.wx[(row, 2)] = e.dot(&pos);
            for (j, tj) in t.iter().enumerate() {
                out.wb[(row, j)] = e.dot(tj);
            }
            let np = n.dot(&pos);
            for k in 0..NB {
                let before = k < i;
                if before {
                    out.dwx[k][(row, 0)] = -e[0];
                    out.dwx[k][(row, 1)] = -e[1];
                }
                out.dwx[k][(row, 2)] = if before { np } else { 0.0 } - nt[k];
                for j in 0..NB {
                    out.dwb[k][(row, j)] = if before { nt[j] } else { 0.0 } - nt[j.max(k)];
                }
            }
            row += 1;
        }
        out
    }

    fn length_scale(&self) -> f64 {
        self.geometry.scale()
    }

    fn singularity_reason(&self) -> &'static str {
        "the three wheel axles meet in a point or are parallel (α1 = α2 for the paper's equal links, or α = ±π)"
    }
}
