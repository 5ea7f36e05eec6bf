//! Which SIMD lanes the NPFEM models' hot kernels run in (the main and auxiliary elements'
//! forces, the nodal tidal field): chosen once when a plant is built, from the CPU and the
//! environment variable `ESAIL_PLANT_SIMD`, or set with [`crate::Plant::set_simd_path`].
//!
//! | path | lanes | results |
//! |---|---|---|
//! | `portable` | one f64 (plain scalar code, any target) | the reference |
//! | `sse2` | two f64 (the x86-64 baseline) | equal to `portable` bit for bit |
//! | `avx2` | four f64 | equal to `portable` bit for bit |
//! | `avx2-fma` | four f64, multiply-adds fused | within a few ulp per kernel, not bit-identical |
//!
//! The default (`auto`) is the widest path that is bit-identical on every machine: `avx2`
//! where the CPU has it, `sse2` on other x86-64 processors, `portable` elsewhere. A lockstep
//! run, its golden digests and the replay of a record made on another machine therefore come
//! out the same on an Intel, an AMD or an older x86-64 processor. `avx2-fma` rounds each fused
//! multiply-add once instead of twice, so its states drift from the others' by round-off
//! (bounded in `plant/tests/simd_paths.rs`): it is opt-in, for speed runs where bit-identity
//! with other machines does not matter.

use std::fmt;

/// Environment variable that forces a path when a plant is built: `auto` (the default),
/// `portable`, `sse2`, `avx2` or `avx2-fma`.
pub const SIMD_ENV: &str = "ESAIL_PLANT_SIMD";

/// The lanes of the hot kernels (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SimdPath {
    /// One f64 lane: scalar code, any target.
    Portable,
    /// Two f64 lanes, SSE2 (every x86-64 processor).
    Sse2,
    /// Four f64 lanes, AVX2; bit-identical to the portable path.
    Avx2,
    /// Four f64 lanes, AVX2 with fused multiply-adds; not bit-identical (opt-in).
    Avx2Fma,
}

/// A path that cannot be used: an unknown name, or instructions this CPU lacks.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum SimdError {
    /// `ESAIL_PLANT_SIMD` holds no path's name.
    #[error(
        "{SIMD_ENV}={0:?}: unknown SIMD path (expected auto, portable, sse2, avx2 or avx2-fma)"
    )]
    UnknownName(String),
    /// The CPU lacks the path's instructions.
    #[error("SIMD path {0}: this CPU lacks its instructions (it supports: {supported})", supported = SimdPath::supported_names())]
    Unsupported(SimdPath),
    /// `ESAIL_PLANT_SIMD` names a path whose instructions the CPU lacks.
    #[error("{SIMD_ENV}={0}: this CPU lacks its instructions (it supports: {supported})", supported = SimdPath::supported_names())]
    UnsupportedInEnv(SimdPath),
}

impl SimdPath {
    /// Every path, narrowest first.
    pub const ALL: [SimdPath; 4] = [
        SimdPath::Portable,
        SimdPath::Sse2,
        SimdPath::Avx2,
        SimdPath::Avx2Fma,
    ];

    /// The name `ESAIL_PLANT_SIMD` takes.
    pub fn name(self) -> &'static str {
        match self {
            SimdPath::Portable => "portable",
            SimdPath::Sse2 => "sse2",
            SimdPath::Avx2 => "avx2",
            SimdPath::Avx2Fma => "avx2-fma",
        }
    }

    /// The path of a name, `None` for `auto` ([`SimdPath::default_for_this_cpu`]).
    pub fn from_name(name: &str) -> Result<Option<SimdPath>, SimdError> {
        match name.trim() {
            "auto" | "" => Ok(None),
            other => SimdPath::ALL
                .into_iter()
                .find(|p| p.name() == other)
                .map(Some)
                .ok_or_else(|| SimdError::UnknownName(name.to_string())),
        }
    }

    /// Whether this CPU has the path's instructions (detected at run time, cached by the
    /// standard library).
    pub fn is_supported(self) -> bool {
        match self {
            SimdPath::Portable => true,
            #[cfg(target_arch = "x86_64")]
            SimdPath::Sse2 => true,
            #[cfg(target_arch = "x86_64")]
            SimdPath::Avx2 => std::arch::is_x86_feature_detected!("avx2"),
            #[cfg(target_arch = "x86_64")]
            SimdPath::Avx2Fma => {
                std::arch::is_x86_feature_detected!("avx2")
                    && std::arch::is_x86_feature_detected!("fma")
            }
            #[cfg(not(target_arch = "x86_64"))]
            _ => false,
        }
    }

    /// The paths this CPU supports, narrowest first.
    pub fn supported() -> Vec<SimdPath> {
        SimdPath::ALL
            .into_iter()
            .filter(|p| p.is_supported())
            .collect()
    }

    /// The default: the widest supported path that is bit-identical to the portable one
    /// (`avx2`, else `sse2`, else `portable`).
    pub fn default_for_this_cpu() -> SimdPath {
        [SimdPath::Avx2, SimdPath::Sse2]
            .into_iter()
            .find(|p| p.is_supported())
            .unwrap_or(SimdPath::Portable)
    }

    /// Whether its results equal the portable path's bit for bit (all but `avx2-fma`).
    pub fn is_bit_identical(self) -> bool {
        self != SimdPath::Avx2Fma
    }

    /// The path `ESAIL_PLANT_SIMD` names (the default when unset or `auto`), checked
    /// against this CPU.
    pub fn from_env() -> Result<SimdPath, SimdError> {
        let named = match std::env::var(SIMD_ENV) {
            Ok(value) => SimdPath::from_name(&value)?,
            Err(_) => None,
        };
        match named {
            Some(path) if !path.is_supported() => Err(SimdError::UnsupportedInEnv(path)),
            Some(path) => Ok(path),
            None => Ok(SimdPath::default_for_this_cpu()),
        }
    }

    /// This path if the CPU supports it.
    pub fn checked(self) -> Result<SimdPath, SimdError> {
        if self.is_supported() {
            Ok(self)
        } else {
            Err(SimdError::Unsupported(self))
        }
    }

    fn supported_names() -> String {
        let names: Vec<&str> = SimdPath::supported().iter().map(|p| p.name()).collect();
        names.join(", ")
    }
}

impl fmt::Display for SimdPath {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_bad_names_are_refused() {
        for p in SimdPath::ALL {
            assert_eq!(SimdPath::from_name(p.name()), Ok(Some(p)));
        }
        assert_eq!(SimdPath::from_name("auto"), Ok(None));
        let err = SimdPath::from_name("avx512").unwrap_err();
        assert!(
            err.to_string().contains("ESAIL_PLANT_SIMD=\"avx512\""),
            "{err}"
        );
        assert!(err.to_string().contains("avx2-fma"), "{err}");
    }

    #[test]
    fn the_default_is_supported_and_bit_identical() {
        let default = SimdPath::default_for_this_cpu();
        assert!(default.is_supported() && default.is_bit_identical());
        assert!(SimdPath::Portable.is_supported());
        #[cfg(target_arch = "x86_64")]
        assert!(SimdPath::Sse2.is_supported());
        for p in SimdPath::supported() {
            assert_eq!(p.checked(), Ok(p));
        }
    }
}
