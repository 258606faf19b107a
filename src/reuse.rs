//! Resetting per-run state in place: [`ResetFrom`] makes a value equal to another without
//! allocating where their buffers have the same sizes, so that an env's reset reuses its
//! `Data` instead of building a new one.

use nalgebra::{Matrix3, Matrix6, Point3, UnitQuaternion, Vector3, Vector6};

/// `self.reset_from(src)` leaves `self` equal to `src`, reusing `self`'s buffers.
pub trait ResetFrom {
    fn reset_from(&mut self, src: &Self);
}

impl<T: Copy> ResetFrom for Vec<T> {
    fn reset_from(&mut self, src: &Self) {
        self.clone_from(src);
    }
}

impl<T: ResetFrom, const N: usize> ResetFrom for [T; N] {
    fn reset_from(&mut self, src: &Self) {
        for (a, b) in self.iter_mut().zip(src) {
            a.reset_from(b);
        }
    }
}

macro_rules! reset_by_copy {
    ($($ty:ty),* $(,)?) => {
        $(impl ResetFrom for $ty {
            fn reset_from(&mut self, src: &Self) {
                *self = *src;
            }
        })*
    };
}

reset_by_copy!(
    f64,
    u64,
    usize,
    bool,
    Vector3<f64>,
    Vector6<f64>,
    Matrix3<f64>,
    Matrix6<f64>,
    Point3<f64>,
    UnitQuaternion<f64>,
);

/// `impl ResetFrom` for a struct, field by field. The struct is destructured exhaustively, so a
/// field added later and not listed here does not compile.
#[macro_export]
macro_rules! reset_from_fields {
    ($ty:ident { $($field:ident),* $(,)? }) => {
        impl $crate::reuse::ResetFrom for $ty {
            fn reset_from(&mut self, src: &Self) {
                let $ty { $($field),* } = src;
                $($crate::reuse::ResetFrom::reset_from(&mut self.$field, $field);)*
            }
        }
    };
}
