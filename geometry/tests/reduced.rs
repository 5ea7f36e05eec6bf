//! The reduced-order attitude model (physics.md §5): the default sail's inertia and the
//! split Φ̈ = F(Φ, Φ̇) + G(Φ) τ. The plant built on it is tested in esail-controllers.

use esail_geometry::{ReducedModel, SailModel};
use glam::DVec3;

#[test]
fn inertia_of_the_default_sail() {
    let m = SailModel::default();
    // (L²/2)(1.5 + 1.4001 + 1.155e-5·1e4/3)·12 = 5e7 · 2.93860 · 12.
    let j = 0.5 * 1e8 * (1.5 + 5176.0 * 2.705e-4 + 1.155e-5 * 1e4 / 3.0) * 12.0;
    assert!((m.transverse_inertia_kg_m2() - j).abs() < 1e-3);
    assert_eq!(m.axial_inertia_kg_m2(), 2.0 * m.transverse_inertia_kg_m2());
}

#[test]
fn euler_accel_inverts_the_input_matrix() {
    let model = ReducedModel::new(&SailModel::default(), 1.495978707e11);
    let e = DVec3::new(-0.6, 0.4, 1.2);
    let r = DVec3::new(1e-5, -2e-5, 3e-6);
    let tau = DVec3::new(30.0, -50.0, 80.0);
    let direct = model.euler_accel(e, r, tau);
    let split = model.drift(e, r) + model.input_matrix(e) * tau;
    assert!((direct - split).length() < 1e-18 + 1e-12 * direct.length());
    let back = model.input_matrix_inverse(e) * (direct - model.drift(e, r));
    assert!((back - tau).length() < 1e-9 * tau.length());
}
