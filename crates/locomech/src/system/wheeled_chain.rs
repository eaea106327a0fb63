//! The three-link kinematic wheeled chain ("wheeled snake").
//!
//! Links `i = 1, 2, 3` of lengths `R_i` carry a wheel at their centre that forbids motion
//! perpendicular to the link. Shape `b = (α1, α2)`: relative joint angles, `θ2 = θ1 + α1`,
//! `θ3 = θ2 + α2`. The fiber is the pose of the body frame: by default the paper's frame
//! ([`BodyFrame::Link1`]: centre of link 1, x-axis along link 1 towards link 2), optionally the
//! centre of the middle link ([`BodyFrame::Middle`], x-axis along link 2).
//!
//! The three wheel constraints give the reduced Pfaffian form `ω_ξ ξ + ω_b ḃ = 0` implemented
//! here; the local connection follows from the generic engine in
//! [`connection::pfaffian`](crate::connection::pfaffian). It is singular where the three
//! wheel axles meet in a point or are parallel: `α1 = α2` for equal links, and `α_i = ±π`.

use crate::Scalar;
use crate::connection::PfaffianSystem;
use crate::param::{InvalidParameter, positive};
use nalgebra::{SMatrix, SVector};
use serde::{Deserialize, Serialize};

/// Where the body frame sits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum BodyFrame {
    /// Centre of link 1, x-axis along link 1 pointing to link 2 (the paper's frame).
    #[default]
    Link1,
    /// Centre of link 2, x-axis along link 2.
    Middle,
}

/// Position and heading of one link centre in the body frame, with their shape derivatives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkKinematics<T> {
    /// Link-centre position in the body frame.
    pub position: SVector<T, 2>,
    /// Link heading relative to the body frame.
    pub heading: T,
    /// `∂position/∂α_j` as columns.
    pub d_position: SMatrix<T, 2, 2>,
    /// `∂heading/∂α_j`.
    pub d_heading: [f64; 2],
}

/// The three-link wheeled chain.
///
/// ```
/// use locomech::system::wheeled_chain::{BodyFrame, WheeledChain};
/// let snake = WheeledChain::new([1.0, 1.5, 1.0], BodyFrame::Link1).unwrap();
/// assert_eq!(snake.lengths(), [1.0, 1.5, 1.0]);
/// assert!(WheeledChain::three_link(-1.0, BodyFrame::Link1).is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WheeledChain {
    lengths: [f64; 3],
    frame: BodyFrame,
}

impl WheeledChain {
    /// A chain with link lengths `[R1, R2, R3]`.
    pub fn new(lengths: [f64; 3], frame: BodyFrame) -> Result<Self, InvalidParameter> {
        for (i, r) in lengths.iter().enumerate() {
            positive(&format!("R{}", i + 1), *r)?;
        }
        Ok(Self { lengths, frame })
    }

    /// The paper's robot: three links of length `R`.
    pub fn three_link(r: f64, frame: BodyFrame) -> Result<Self, InvalidParameter> {
        positive("R", r)?;
        Self::new([r; 3], frame)
    }

    /// Link lengths `[R1, R2, R3]`.
    pub fn lengths(&self) -> [f64; 3] {
        self.lengths
    }

    /// The body frame.
    pub fn frame(&self) -> BodyFrame {
        self.frame
    }

    /// The same chain with another body frame.
    pub fn with_frame(&self, frame: BodyFrame) -> Self {
        Self { frame, ..*self }
    }

    /// Link-centre positions and headings in the body frame (with shape derivatives).
    pub fn links<T: Scalar>(&self, b: &SVector<T, 2>) -> [LinkKinematics<T>; 3] {
        let half = |r: f64| T::cst(0.5 * r);
        let [r1, r2, r3] = self.lengths;
        let heading = [T::zero(), b[0], b[0] + b[1]];
        let d_heading = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]];
        let u = heading.map(|h| SVector::<T, 2>::new(h.cos(), h.sin()));
        let perp = |v: &SVector<T, 2>| SVector::<T, 2>::new(-v[1], v[0]);
        let p1 = SVector::<T, 2>::zeros();
        let p2 = u[0] * half(r1) + u[1] * half(r2);
        let p3 = p2 + u[1] * half(r2) + u[2] * half(r3);
        let z = SVector::<T, 2>::zeros();
        let dp1 = SMatrix::<T, 2, 2>::zeros();
        let dp2 = SMatrix::<T, 2, 2>::from_columns(&[perp(&u[1]) * half(r2), z]);
        let dp3 = SMatrix::<T, 2, 2>::from_columns(&[
            perp(&u[1]) * T::cst(r2) + perp(&u[2]) * half(r3),
            perp(&u[2]) * half(r3),
        ]);
        let link1 = [
            LinkKinematics {
                position: p1,
                heading: heading[0],
                d_position: dp1,
                d_heading: d_heading[0],
            },
            LinkKinematics {
                position: p2,
                heading: heading[1],
                d_position: dp2,
                d_heading: d_heading[1],
            },
            LinkKinematics {
                position: p3,
                heading: heading[2],
                d_position: dp3,
                d_heading: d_heading[2],
            },
        ];
        match self.frame {
            BodyFrame::Link1 => link1,
            BodyFrame::Middle => {
                // Re-express in the frame h = (p2, θ2 − θ1): q = Rot(−α1)(p − p2), ψ = heading − α1,
                // ∂q/∂α_j = Rot(−α1)(∂p/∂α_j − ∂p2/∂α_j) − (∂α1/∂α_j) perp(q).
                let frame = link1[1];
                let (s, c) = frame.heading.sin_cos();
                let rot_t = SMatrix::<T, 2, 2>::new(c, s, -s, c);
                link1.map(|l| {
                    let q = rot_t * (l.position - frame.position);
                    let mut dq = rot_t * (l.d_position - frame.d_position);
                    for j in 0..2 {
                        let corr = perp(&q) * T::cst(frame.d_heading[j]);
                        let mut col = dq.column_mut(j);
                        col -= corr;
                    }
                    LinkKinematics {
                        position: q,
                        heading: l.heading - frame.heading,
                        d_position: dq,
                        d_heading: [l.d_heading[0] - frame.d_heading[0], l.d_heading[1] - frame.d_heading[1]],
                    }
                })
            }
        }
    }
}

impl PfaffianSystem<2> for WheeledChain {
    /// Row `i`: the velocity of wheel `i` perpendicular to its link vanishes,
    /// `n_i · (ξ_lin + ξθ perp(p_i) + ∂p_i/∂b ḃ) = 0` with `n_i = (−sin ψ_i, cos ψ_i)`.
    fn pfaffian<T: Scalar>(&self, b: &SVector<T, 2>) -> (SMatrix<T, 3, 3>, SMatrix<T, 3, 2>) {
        let links = self.links(b);
        let mut wx = SMatrix::<T, 3, 3>::zeros();
        let mut wb = SMatrix::<T, 3, 2>::zeros();
        for (i, l) in links.iter().enumerate() {
            let (s, c) = l.heading.sin_cos();
            let n = SVector::<T, 2>::new(-s, c);
            wx[(i, 0)] = n[0];
            wx[(i, 1)] = n[1];
            wx[(i, 2)] = c * l.position[0] + s * l.position[1];
            for j in 0..2 {
                wb[(i, j)] = n.dot(&l.d_position.column(j));
            }
        }
        (wx, wb)
    }

    fn singularity_reason(&self) -> &'static str {
        "the three wheel axles meet in a point or are parallel (α1 = α2 for equal links, or α = ±π)"
    }
}
