//! Vector types and physical constants used by the plant (physics.md section 2). The
//! constants are defined once, in `esail_geometry::constants`, and re-exported here.
//!
//! `glam::DVec3` in the hot loops (fast, `Copy`); nalgebra only for dense checks and the small
//! dense systems of the equilibrium solver.

pub use glam::{DMat3, DVec3};

pub(crate) mod lanes;
#[cfg(target_arch = "x86_64")]
pub(crate) mod pair;
#[cfg(target_arch = "x86_64")]
pub(crate) mod quad;

pub use esail_geometry::constants::{
    AU_M, ELEMENTARY_CHARGE_C, MU_SUN_M3_S2, PROTON_MASS_KG, VACUUM_PERMITTIVITY_F_M,
};

/// Rotation of `v` by `angle_rad` about the unit axis `axis` (Rodrigues).
pub fn rotate_about(v: DVec3, axis: DVec3, angle_rad: f64) -> DVec3 {
    let (s, c) = angle_rad.sin_cos();
    v * c + axis.cross(v) * s + axis * axis.dot(v) * (1.0 - c)
}

/// The constants of [`exp_in_range`] (fdlibm's `e_exp.c`), for SIMD versions of it.
pub mod exp_constants {
    // fdlibm's values, by their bits (as e_exp.c gives them).
    /// ln 2, leading bits (k·LN2_HI is exact for |k| < 2¹¹).
    pub const LN2_HI: f64 = f64::from_bits(0x3fe6_2e42_fee0_0000);
    /// ln 2 − LN2_HI.
    pub const LN2_LO: f64 = f64::from_bits(0x3dea_39ef_3579_3c76);
    /// 1 / ln 2.
    pub const INV_LN2: f64 = std::f64::consts::LOG2_E;
    /// Coefficients of the rational approximation on |r| ≤ ½ ln 2.
    pub const P1: f64 = f64::from_bits(0x3fc5_5555_5555_553e);
    /// See [`P1`].
    pub const P2: f64 = f64::from_bits(0xbf66_c16c_16be_bd93);
    /// See [`P1`].
    pub const P3: f64 = f64::from_bits(0x3f11_566a_af25_de2c);
    /// See [`P1`].
    pub const P4: f64 = f64::from_bits(0xbebb_bd41_c5d2_6bf1);
    /// See [`P1`].
    pub const P5: f64 = f64::from_bits(0x3e66_3769_72be_a4d0);
    /// 1.5·2⁵²: adding it rounds to an integer (to nearest even) and leaves that integer
    /// in the low bits.
    pub const SHIFT: f64 = 6_755_399_441_055_744.0;
}

/// eˣ without a branch or a call, so that a loop of it vectorizes, for |x| < 700 (the caller
/// checks the range; outside it the value is wrong). The argument reduction and the rational
/// approximation of fdlibm's `e_exp.c` (x = k ln2 + r, |r| ≤ ½ ln2, error < 1 ulp), with k
/// rounded by the 1.5·2⁵² shift instead of a conversion.
#[inline(always)]
pub fn exp_in_range(x: f64) -> f64 {
    use exp_constants::*;
    let shifted = x * INV_LN2 + SHIFT;
    let k = shifted - SHIFT;
    let k_bits = shifted.to_bits().wrapping_sub(SHIFT.to_bits());
    let hi = x - k * LN2_HI;
    let lo = k * LN2_LO;
    let r = hi - lo;
    let t = r * r;
    let c = r - t * (P1 + t * (P2 + t * (P3 + t * (P4 + t * P5))));
    let y = 1.0 - ((lo - (r * c) / (2.0 - c)) - hi);
    // 2^k for |k| < 1022, from its exponent bits.
    y * f64::from_bits(k_bits.wrapping_add(1023) << 52)
}

#[cfg(test)]
mod tests {
    use super::exp_in_range;

    /// Distance in units in the last place between two positive finite values.
    fn ulps(a: f64, b: f64) -> u64 {
        a.to_bits().abs_diff(b.to_bits())
    }

    #[test]
    fn exp_constants_are_fdlibms_decimal_values() {
        use super::exp_constants::*;
        #[allow(clippy::excessive_precision, clippy::approx_constant)]
        let decimal = [
            (LN2_HI, 6.931_471_803_691_238_164_90e-1),
            (LN2_LO, 1.908_214_929_270_587_700_02e-10),
            (INV_LN2, 1.442_695_040_888_963_387_00),
            (P1, 1.666_666_666_666_660_190_37e-1),
            (P2, -2.777_777_777_701_559_338_42e-3),
            (P3, 6.613_756_321_437_934_361_17e-5),
            (P4, -1.653_390_220_546_525_153_90e-6),
            (P5, 4.138_136_797_057_238_460_39e-8),
        ];
        for (bits, value) in decimal {
            assert_eq!(bits, value);
        }
    }

    #[test]
    fn exp_in_range_is_within_one_ulp_of_the_library_exp() {
        let mut worst = 0;
        // Dense over the force law's arguments, sparse over the whole range.
        let dense = (0..200_000).map(|i| 0.25 + i as f64 * 5e-5);
        let wide = (-70_000..70_000).map(|i| i as f64 * 0.01 + 0.003_7);
        for x in dense.chain(wide) {
            let (got, want) = (exp_in_range(x), x.exp());
            worst = worst.max(ulps(got, want));
            assert!(ulps(got, want) <= 1, "exp({x}) = {got:e}, library {want:e}");
        }
        assert_eq!(exp_in_range(0.0), 1.0);
        assert!(ulps(exp_in_range(1.0), std::f64::consts::E) <= 1);
        println!("largest difference from the library exp: {worst} ulp");
    }
}
