//! The vector types this crate uses: glam for 3-vectors and 3×3 matrices in hot paths,
//! nalgebra only for the small symmetric eigenproblem of the plane fit.

pub use glam::{DMat3, DVec3};
pub(crate) use nalgebra::{Matrix3, SymmetricEigen};
