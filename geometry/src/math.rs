//! The vector types of this crate: glam for 3-vectors and 3×3 matrices (fast, `Copy`, the
//! types of the plant's, the estimator's and the controllers' hot paths), nalgebra only for
//! the small symmetric eigenproblem of the plane fit ([`crate::shape::fit_plane`]).

pub use glam::{DMat3, DVec3};
pub(crate) use nalgebra::{Matrix3, SymmetricEigen};
