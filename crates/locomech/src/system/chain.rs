//! The geometry shared by planar chains: `n` links joined end to end by revolute joints, their
//! body frames, and the walk along the chain that gives every link's centre, direction and shape
//! derivatives in the link-1 frame or in the chosen body frame.
//!
//! Links `i = 1 … n` of lengths `R_i` are joined at their ends. Shape `b = (α1 … α_{n−1})`: the
//! relative joint angles, `ψ_{i+1} = ψ_i + α_i` for the link headings. The kinds of chain
//! ([`WheeledChain`](super::wheeled_chain::WheeledChain),
//! [`ViscousChain`](super::viscous_chain::ViscousChain)) add what touches the ground or the
//! fluid; the frames and the walk are this module's.

// Indexing cannot panic here: link and joint indices run below the validated link count
// (n = NB + 1 ≤ MAX_LINKS) and the fixed 2-, 3- and NB-dimensional vectors and matrices.
#![allow(clippy::indexing_slicing)]

use crate::Scalar;
use crate::connection::optimal::PolynomialFrame;
use crate::lie::Pose;
use crate::param::{InvalidParameter, finite, positive};
use crate::system::Body;
use nalgebra::{SMatrix, SVector};

/// The most links a chain may have.
pub const MAX_LINKS: usize = 6;

/// Where the body frame sits.
#[derive(Debug, Clone, PartialEq)]
pub enum BodyFrame {
    /// Centre of link 1, x-axis along link 1 pointing to link 2 (the paper's frame).
    Link1,
    /// Centre of link 2, x-axis along link 2 (the middle link of a three-link chain).
    Middle,
    /// On link `index` (0-based) at `offset` from its centre along it, x-axis along the link.
    Link {
        /// The link (0-based).
        index: usize,
        /// Distance from the link's centre along the link (length units).
        offset: f64,
    },
    /// The centre of mass of the links (masses at their centres), x-axis at the mass-weighted
    /// mean of the link headings.
    CentreOfMass {
        /// One mass per link.
        masses: Vec<f64>,
    },
    /// A shape-dependent frame `h(b)` relative to the link-1 frame, e.g. the
    /// minimum-perturbation frame of
    /// [`WheeledChain::minimum_perturbation`](super::wheeled_chain::WheeledChain::minimum_perturbation).
    Polynomial(PolynomialFrame),
}

/// Why a chain cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ChainError {
    /// A length, position, angle or mass is out of range.
    #[error(transparent)]
    Parameter(#[from] InvalidParameter),
    /// The number of links is not supported, or does not match the shape dimension.
    #[error("a chain needs 2 to {MAX_LINKS} links{}, got {links}", expected.map_or(String::new(), |e| format!(" ({e} for this shape space)")))]
    Links {
        /// The links given.
        links: usize,
        /// The links the shape dimension implies.
        expected: Option<usize>,
    },
    /// More than three wheels: the wheels constrain the joints too.
    #[error(
        "{wheels} wheels on a {links}-link chain over-constrain the joints: the shape velocities must then satisfy {} constraint{}",
        wheels - 3,
        if *wheels == 4 { "" } else { "s" }
    )]
    OverConstrained {
        /// Wheels.
        wheels: usize,
        /// Links.
        links: usize,
    },
    /// Fewer than three wheels: the body velocity is not determined by the joints.
    #[error(
        "{wheels} wheel{} on a {links}-link chain leave the body velocity undetermined: a kinematic chain needs exactly three wheels",
        if *wheels == 1 { "" } else { "s" }
    )]
    UnderConstrained {
        /// Wheels.
        wheels: usize,
        /// Links.
        links: usize,
    },
    /// The three wheels' constraints are dependent at every shape.
    #[error("the wheels' constraints are dependent at every shape (e.g. two wheels at the same point of one link)")]
    Dependent,
    /// The body frame names a link that does not exist.
    #[error("the body frame is on link {index} (1-based), but the chain has {links} links", index = index + 1)]
    FrameLink {
        /// The link (0-based).
        index: usize,
        /// Links.
        links: usize,
    },
    /// A shape-dependent frame for another number of joints.
    #[error("the body frame is defined for {joints} joints, but the chain has {expected}")]
    FrameJoints {
        /// The frame's joints.
        joints: usize,
        /// The chain's.
        expected: usize,
    },
    /// The centre-of-mass frame needs one mass per link.
    #[error("the centre-of-mass frame needs one mass per link: {masses} given for {links} links")]
    Masses {
        /// Masses given.
        masses: usize,
        /// Links.
        links: usize,
    },
}

/// One link's direction `u_i`, centre `p_i` and `∂p_i/∂b` in the link-1 frame (lengths in the
/// units of a walk along the chain).
#[derive(Clone, Copy)]
pub(crate) struct LinkState<T: Scalar, const NB: usize> {
    pub(crate) u: SVector<T, 2>,
    pub(crate) p: SVector<T, 2>,
    pub(crate) dp: SMatrix<T, 2, NB>,
}

/// What a frame needs from a walk: the state of its link, or the mass-weighted sums of all.
pub(crate) enum FrameSum<'a, T: Scalar, const NB: usize> {
    Identity,
    OnLink {
        index: usize,
        offset: f64,
        at: Option<LinkState<T, NB>>,
    },
    CentreOfMass {
        weights: &'a [f64],
        p: SVector<T, 2>,
        dp: SMatrix<T, 2, NB>,
    },
    Polynomial(&'a PolynomialFrame),
}

pub(crate) fn perp<T: Scalar>(v: &SVector<T, 2>) -> SVector<T, 2> {
    SVector::<T, 2>::new(-v[1], v[0])
}

/// `v · f` for a plain number `f` (cheaper than a constant of the scalar type for dual numbers).
#[inline(always)]
pub(crate) fn times<T: Scalar>(v: &SVector<T, 2>, f: f64) -> SVector<T, 2> {
    SVector::<T, 2>::new(v[0] * f, v[1] * f)
}

/// The links' lengths and the body frame of a chain of `NB + 1` links, with what a walk along
/// it needs precomputed.
#[derive(Debug, Clone, PartialEq)]
pub struct ChainGeometry<const NB: usize> {
    lengths: Vec<f64>,
    frame: BodyFrame,
    /// The length scale `L` (the longest link).
    scale: f64,
    /// Half link lengths in units of `scale`.
    halves: Vec<f64>,
    /// The centre-of-mass frame's normalised masses (empty for other frames).
    weights: Vec<f64>,
    /// Whether the body frame is the link-1 frame (no change of frame).
    identity_frame: bool,
}

impl<const NB: usize> ChainGeometry<NB> {
    /// The geometry of `NB + 1` links of the given lengths in `frame`.
    ///
    /// # Errors
    /// [`ChainError`] for a wrong number of links, a length that is not finite and positive
    /// (named `R1`, `R2`, …), a frame on a link that does not exist, bad frame masses, or a
    /// shape-dependent frame for another number of joints.
    pub fn new(lengths: Vec<f64>, frame: BodyFrame) -> Result<Self, ChainError> {
        let n = lengths.len();
        if !(2..=MAX_LINKS).contains(&n) || n != NB + 1 {
            return Err(ChainError::Links {
                links: n,
                expected: (NB < MAX_LINKS).then_some(NB + 1),
            });
        }
        for (i, l) in lengths.iter().enumerate() {
            positive(&format!("R{}", i + 1), *l)?;
        }
        match &frame {
            BodyFrame::Middle if n < 2 => return Err(ChainError::FrameLink { index: 1, links: n }),
            BodyFrame::Link { index, offset } => {
                if *index >= n {
                    return Err(ChainError::FrameLink {
                        index: *index,
                        links: n,
                    });
                }
                finite("frame offset", *offset)?;
            }
            BodyFrame::CentreOfMass { masses } => {
                if masses.len() != n {
                    return Err(ChainError::Masses {
                        masses: masses.len(),
                        links: n,
                    });
                }
                for (i, m) in masses.iter().enumerate() {
                    positive(&format!("m{}", i + 1), *m)?;
                }
            }
            BodyFrame::Polynomial(f) if f.joints() != NB => {
                return Err(ChainError::FrameJoints {
                    joints: f.joints(),
                    expected: NB,
                });
            }
            _ => {}
        }
        let scale = lengths.iter().fold(0.0f64, |m, l| m.max(*l));
        let halves = lengths.iter().map(|l| 0.5 * l / scale).collect();
        let weights = match &frame {
            BodyFrame::CentreOfMass { masses } => {
                let total: f64 = masses.iter().sum();
                masses.iter().map(|m| m / total).collect()
            }
            _ => Vec::new(),
        };
        let identity_frame = matches!(frame, BodyFrame::Link1) || frame == BodyFrame::Link { index: 0, offset: 0.0 };
        Ok(Self {
            lengths,
            frame,
            scale,
            halves,
            weights,
            identity_frame,
        })
    }

    /// Link lengths.
    pub fn lengths(&self) -> &[f64] {
        &self.lengths
    }

    /// The body frame.
    pub fn frame(&self) -> &BodyFrame {
        &self.frame
    }

    /// The length scale `L`: the longest link.
    pub fn scale(&self) -> f64 {
        self.scale
    }

    /// Half link lengths in units of [`Self::scale`].
    pub(crate) fn halves(&self) -> &[f64] {
        &self.halves
    }

    /// Whether the body frame is the link-1 frame.
    pub fn is_link1_frame(&self) -> bool {
        self.identity_frame
    }

    /// Walks the chain (link states in the link-1 frame, lengths times `unit`) and returns the
    /// body frame's pose `h(b)` in the link-1 frame with `J_h = h⁻¹ ∂h/∂b` (`None` for the
    /// link-1 frame itself).
    #[inline(always)]
    pub(crate) fn walk_to_frame<T: Scalar>(
        &self,
        b: &SVector<T, NB>,
        unit: f64,
        mut visit: impl FnMut(usize, &LinkState<T, NB>),
    ) -> Option<(Pose<T>, SMatrix<T, 3, NB>)> {
        let mut sum = self.frame_sum::<T>();
        self.walk(b, unit, |i, st| {
            Self::accumulate(&mut sum, i, st);
            visit(i, st);
        });
        Self::frame_map(b, sum, unit)
    }

    /// Walks the chain from link 1, handing each link's state (in the link-1 frame, lengths
    /// multiplied by `unit`) to `visit`; no storage, one sine/cosine pair per joint.
    #[inline(always)]
    pub(crate) fn walk<T: Scalar>(
        &self,
        b: &SVector<T, NB>,
        unit: f64,
        mut visit: impl FnMut(usize, &LinkState<T, NB>),
    ) {
        let mut st = LinkState {
            u: SVector::<T, 2>::new(T::one(), T::zero()),
            p: SVector::<T, 2>::zeros(),
            dp: SMatrix::<T, 2, NB>::zeros(),
        };
        visit(0, &st);
        // n = NB + 1 links (validated): a constant bound the compiler can unroll
        for i in 1..=NB {
            // u_i = u_{i−1} rotated by α_i (complex multiplication)
            let (s, c) = b[i - 1].sincos();
            let prev = st.u;
            let u = SVector::<T, 2>::new(prev[0] * c - prev[1] * s, prev[0] * s + prev[1] * c);
            // unit is 1/L (constraints) or 1 (the caller's units)
            let (h0, h1) = if unit == 1.0 {
                (0.5 * self.lengths[i - 1], 0.5 * self.lengths[i])
            } else {
                (self.halves[i - 1], self.halves[i])
            };
            st.p += times(&prev, h0) + times(&u, h1);
            // ∂u_m/∂α_j = perp(u_m) for j < m
            let (q0, q1) = (times(&perp(&prev), h0), times(&perp(&u), h1));
            for j in 0..NB.min(i) {
                let mut col = st.dp.column_mut(j);
                if j + 1 < i {
                    col += q0;
                }
                col += q1;
            }
            st.u = u;
            visit(i, &st);
        }
    }

    /// The frame's accumulator for a walk.
    pub(crate) fn frame_sum<T: Scalar>(&self) -> FrameSum<'_, T, NB> {
        match &self.frame {
            BodyFrame::Link1 => FrameSum::Identity,
            BodyFrame::Link { index: 0, offset } if *offset == 0.0 => FrameSum::Identity,
            BodyFrame::Middle => FrameSum::OnLink {
                index: 1,
                offset: 0.0,
                at: None,
            },
            BodyFrame::Link { index, offset } => FrameSum::OnLink {
                index: *index,
                offset: *offset,
                at: None,
            },
            BodyFrame::CentreOfMass { .. } => FrameSum::CentreOfMass {
                weights: &self.weights,
                p: SVector::zeros(),
                dp: SMatrix::zeros(),
            },
            BodyFrame::Polynomial(f) => FrameSum::Polynomial(f),
        }
    }

    /// The pose `h(b)` of the frame in the link-1 frame and `J_h = h⁻¹ ∂h/∂b` after a walk
    /// (`None` for the link-1 frame itself); `unit` as in the walk.
    pub(crate) fn frame_map<T: Scalar>(
        b: &SVector<T, NB>,
        sum: FrameSum<'_, T, NB>,
        unit: f64,
    ) -> Option<(Pose<T>, SMatrix<T, 3, NB>)> {
        match sum {
            FrameSum::Identity => None,
            FrameSum::OnLink { index: k, offset, at } => {
                let st = at?;
                let off = T::cst(offset * unit);
                let pos = st.p + st.u * off;
                let pu = perp(&st.u) * off;
                let heading = (0..k).fold(T::zero(), |acc, j| acc + b[j]);
                let mut jh = SMatrix::<T, 3, NB>::zeros();
                for j in 0..NB {
                    let mut v = st.dp.column(j).into_owned();
                    if j < k {
                        v += pu;
                    }
                    // Rot(−ψ_k) v = (u_k · v, perp(u_k) · v)
                    jh[(0, j)] = st.u.dot(&v);
                    jh[(1, j)] = perp(&st.u).dot(&v);
                    jh[(2, j)] = if j < k { T::one() } else { T::zero() };
                }
                Some((Pose::new(pos[0], pos[1], heading), jh))
            }
            FrameSum::CentreOfMass { weights, p, dp } => {
                // mean heading Σ w_i ψ_i, ψ_i = α_1 + … + α_{i−1}: ∂/∂α_j = Σ_{i > j} w_i
                let mut heading = T::zero();
                let mut dheading = [0.0; NB];
                for (j, dh) in dheading.iter_mut().enumerate() {
                    *dh = weights.iter().skip(j + 1).sum();
                    heading += b[j] * T::cst(*dh);
                }
                let (s, c) = heading.sincos();
                let mut jh = SMatrix::<T, 3, NB>::zeros();
                for j in 0..NB {
                    let v = dp.column(j);
                    jh[(0, j)] = c * v[0] + s * v[1];
                    jh[(1, j)] = -s * v[0] + c * v[1];
                    jh[(2, j)] = T::cst(dheading[j]);
                }
                Some((Pose::new(p[0], p[1], heading), jh))
            }
            FrameSum::Polynomial(f) => Some(f.pose_and_jacobian(b, unit)),
        }
    }

    /// Feeds one link's state to a frame accumulator.
    #[inline(always)]
    pub(crate) fn accumulate<T: Scalar>(sum: &mut FrameSum<'_, T, NB>, i: usize, st: &LinkState<T, NB>) {
        match sum {
            FrameSum::Identity | FrameSum::Polynomial(_) => {}
            FrameSum::OnLink { index, at, .. } => {
                if *index == i {
                    *at = Some(*st);
                }
            }
            FrameSum::CentreOfMass { weights, p, dp } => {
                let w = T::cst(weights[i]);
                *p += st.p * w;
                *dp += st.dp * w;
            }
        }
    }

    /// Link `i`'s centre and heading in the link-1 frame, from its state.
    pub(crate) fn link_body<T: Scalar>(b: &SVector<T, NB>, st: &LinkState<T, NB>, i: usize) -> Body<T, NB> {
        Body {
            position: st.p,
            heading: (0..i).fold(T::zero(), |acc, j| acc + b[j]),
            direction: st.u,
            d_position: st.dp,
            d_heading: SVector::<f64, NB>::from_fn(|j, _| if j < i { 1.0 } else { 0.0 }),
        }
    }

    /// A body given in the link-1 frame, re-expressed in the frame `h` (with `J_h`):
    /// `q = Rot(−θ_h)(p − p_h)`, `ψ' = ψ − θ_h`,
    /// `∂q/∂b_j = Rot(−θ_h)(∂p/∂b_j − ∂p_h/∂b_j) − (∂θ_h/∂b_j) perp(q)`.
    pub(crate) fn in_frame<T: Scalar>(l: Body<T, NB>, h: &Pose<T>, jh: &SMatrix<T, 3, NB>) -> Body<T, NB> {
        let (s, c) = h.theta.sincos();
        let rot_t = SMatrix::<T, 2, 2>::new(c, s, -s, c);
        let ph = SVector::<T, 2>::new(h.x, h.y);
        // ∂p_h/∂b = Rot(θ_h) J_h[0..2]
        let dph = rot_t.transpose() * jh.fixed_rows::<2>(0);
        let dth: SVector<f64, NB> = SVector::from_fn(|j, _| jh[(2, j)].value());
        let q = rot_t * (l.position - ph);
        let mut dq = rot_t * (l.d_position - dph);
        for j in 0..NB {
            let corr = perp(&q) * T::cst(dth[j]);
            let mut col = dq.column_mut(j);
            col -= corr;
        }
        Body {
            position: q,
            heading: l.heading - h.theta,
            direction: rot_t * l.direction,
            d_position: dq,
            d_heading: l.d_heading - dth,
        }
    }

    /// The links' centres and headings in the body frame (lengths in the caller's units), with
    /// their shape derivatives, handed to `each` in link order.
    pub(crate) fn each_body<T: Scalar>(&self, b: &SVector<T, NB>, mut each: impl FnMut(usize, Body<T, NB>)) {
        let mut sum = self.frame_sum::<T>();
        if matches!(sum, FrameSum::Identity) {
            self.walk(b, 1.0, |i, st| each(i, Self::link_body(b, st, i)));
            return;
        }
        let mut link1 = [None; MAX_LINKS];
        self.walk(b, 1.0, |i, st| {
            Self::accumulate(&mut sum, i, st);
            link1[i] = Some(Self::link_body(b, st, i));
        });
        let map = Self::frame_map(b, sum, 1.0);
        for (i, l) in link1.into_iter().enumerate() {
            if let Some(l) = l {
                each(
                    i,
                    match &map {
                        None => l,
                        Some((h, jh)) => Self::in_frame(l, h, jh),
                    },
                );
            }
        }
    }
}
