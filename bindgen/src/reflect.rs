//! The one description of the bus payloads that both outputs are rendered from.
//!
//! Each payload is described by `describe!`, which takes the struct's field names only:
//! offsets come from `core::mem::offset_of!`, sizes and alignments from `size_of` /
//! `align_of`, field types from [`Reflect`] on the field's own Rust type. The macro also
//! writes an exhaustive destructuring pattern of the struct (no `..`), so a field added to or
//! removed from a payload in `esail-bus` without updating its `describe!` line is a compile
//! error, not a silent omission. [`Layout::check_coverage`] proves at run time that the listed
//! fields tile the struct in declaration order with only alignment padding between them.

/// The type of one field, as the bindings spell it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Ty {
    /// `u32`.
    U32,
    /// `u64`.
    U64,
    /// `f64`.
    F64,
    /// `[T; N]`.
    Array(Box<Ty>, usize),
    /// A described struct, by its Rust name.
    Struct(&'static str),
}

impl Ty {
    /// True for `[f64; 3]`, which the payloads only use as `esail_bus::Vec3`.
    pub fn is_vec3(&self) -> bool {
        matches!(self, Ty::Array(elem, 3) if **elem == Ty::F64)
    }
}

/// A Rust type that the bindings can name.
pub trait Reflect {
    /// Its description.
    fn ty() -> Ty;
}

impl Reflect for u32 {
    fn ty() -> Ty {
        Ty::U32
    }
}
impl Reflect for u64 {
    fn ty() -> Ty {
        Ty::U64
    }
}
impl Reflect for f64 {
    fn ty() -> Ty {
        Ty::F64
    }
}
impl<T: Reflect, const N: usize> Reflect for [T; N] {
    fn ty() -> Ty {
        Ty::Array(Box::new(T::ty()), N)
    }
}

/// One field of a struct, as the Rust compiler laid it out.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Field {
    /// Field name (the Rust identifier).
    pub name: &'static str,
    /// `offset_of!`, bytes.
    pub offset: usize,
    /// `size_of` of the field's type, bytes.
    pub size: usize,
    /// `align_of` of the field's type, bytes.
    pub align: usize,
    /// Its type.
    pub ty: Ty,
}

/// A struct as the Rust compiler laid it out.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Layout {
    /// Rust name (the bindings prefix it: `esail_PlantState` in C, `PlantState` in Python).
    pub name: &'static str,
    /// `size_of`, bytes.
    pub size: usize,
    /// `align_of`, bytes.
    pub align: usize,
    /// Fields in declaration order.
    pub fields: Vec<Field>,
}

/// Where a [`Layout`] does not tile its struct.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CoverageError {
    /// Struct name.
    pub name: &'static str,
    /// What is wrong.
    pub problem: String,
}

impl Layout {
    /// Checks that the fields, in the order listed, start at increasing offsets, never
    /// overlap, leave gaps only where the next field's alignment forces them (gap < its
    /// alignment), and end within the struct's trailing padding. With the compile-time
    /// exhaustive pattern of `describe!` this proves the description is the struct.
    pub fn check_coverage(&self) -> Result<(), CoverageError> {
        let fail = |problem: String| {
            Err(CoverageError {
                name: self.name,
                problem,
            })
        };
        let mut end = 0usize;
        for f in &self.fields {
            if f.offset < end {
                return fail(format!(
                    "field {} at offset {} overlaps or precedes the previous field (ends at {end}): \
                     fields are not listed in declaration order",
                    f.name, f.offset
                ));
            }
            if f.offset - end >= f.align {
                return fail(format!(
                    "{} bytes before field {} (offset {}) are more than alignment padding: \
                     a field is missing from the description, or the fields are not listed in \
                     declaration order",
                    f.offset - end,
                    f.name,
                    f.offset
                ));
            }
            end = f.offset + f.size;
        }
        if end > self.size || self.size - end >= self.align {
            return fail(format!(
                "fields end at {end} but the struct is {} bytes (alignment {}): \
                 a field is missing from the description",
                self.size, self.align
            ));
        }
        Ok(())
    }

    /// Padding bytes (the struct's size minus its fields' sizes).
    pub fn padding(&self) -> usize {
        self.size - self.fields.iter().map(|f| f.size).sum::<usize>()
    }
}

/// A struct whose layout is described.
pub trait Described: Reflect {
    /// Its layout.
    fn layout() -> Layout;
}

#[doc(hidden)]
pub fn field<S, F: Reflect>(name: &'static str, offset: usize, _get: fn(&S) -> &F) -> Field {
    Field {
        name,
        offset,
        size: size_of::<F>(),
        align: align_of::<F>(),
        ty: F::ty(),
    }
}

/// Describes the struct `$t` by its field names, in declaration order.
///
/// Every field must be listed: the macro destructures `$t` with exactly these names and no
/// `..`, so a missing, extra or misspelled name does not compile.
#[macro_export]
macro_rules! describe {
    ($t:ident { $($f:ident),+ $(,)? }) => {
        impl $crate::reflect::Reflect for $t {
            fn ty() -> $crate::reflect::Ty {
                $crate::reflect::Ty::Struct(stringify!($t))
            }
        }
        impl $crate::reflect::Described for $t {
            fn layout() -> $crate::reflect::Layout {
                // Compile-time completeness: this pattern names every field of the struct and
                // has no `..`. If it fails to compile, add the new field's name to the
                // `describe!` line in bindgen/src/payloads.rs (in declaration order), then run
                // `cargo run -p esail-bindgen -- --write`. Do not add `..` (rustc suggests it
                // when a field is missing): it would let the bindings miss the field.
                #[allow(dead_code)]
                fn every_field_is_listed(value: &$t) {
                    let $t { $($f: _),+ } = value;
                }
                $crate::reflect::Layout {
                    name: stringify!($t),
                    size: ::core::mem::size_of::<$t>(),
                    align: ::core::mem::align_of::<$t>(),
                    fields: vec![$(
                        $crate::reflect::field::<$t, _>(
                            stringify!($f),
                            ::core::mem::offset_of!($t, $f),
                            |value: &$t| &value.$f,
                        )
                    ),+],
                }
            }
        }
    };
}
