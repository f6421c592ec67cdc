//! Transitions between shots (paper section 7, DESIGN section 5): basis paths around each
//! subject, the normative blend problem and its solver.
//!
//! Owns: the basis paths `sigma_i(u)`, the exact integrator-chain discretisation of the blend
//! `w(u)`, its B-spline parametrisation, the per-sample feasible sets of `w_k` (and what an end
//! that touches a sphere asks of the blend there), the box QPs, and
//! the optimal, continuously safe blend found with one convex (clarabel) solve per choice of side
//! around each subject. Pure: the solve time is measured by the caller.

pub mod basis;
pub mod blend;
pub mod ends;
pub mod qp;
pub mod sides;
pub mod solver;
pub mod spline;
