//! The guarantee that no result carries NaN or infinity: every result type says whether all its
//! numbers are finite, and the entry points refuse to return one that is not.

use super::C64;

pub trait Finite {
    fn is_finite(&self) -> bool;
}

impl Finite for f64 {
    fn is_finite(&self) -> bool {
        f64::is_finite(*self)
    }
}

impl Finite for C64 {
    fn is_finite(&self) -> bool {
        self.re.is_finite() && self.im.is_finite()
    }
}

impl<T: Finite> Finite for Option<T> {
    fn is_finite(&self) -> bool {
        self.as_ref().is_none_or(Finite::is_finite)
    }
}

impl<A: Finite, B: Finite> Finite for (A, B) {
    fn is_finite(&self) -> bool {
        self.0.is_finite() && self.1.is_finite()
    }
}

/// A map of numbers by any key (sensitivities by parameter or by load field).
impl<K> Finite for std::collections::BTreeMap<K, f64> {
    fn is_finite(&self) -> bool {
        self.values().all(|v| v.is_finite())
    }
}

impl<T: Finite> Finite for Vec<T> {
    fn is_finite(&self) -> bool {
        self.iter().all(Finite::is_finite)
    }
}

macro_rules! no_floats {
    ($($t:ty),*) => { $(impl Finite for $t { fn is_finite(&self) -> bool { true } })* };
}
no_floats!(bool, usize, u32, i64, String, &'static str);

/// `impl Finite` for a struct: finite when each listed field is.
#[macro_export]
macro_rules! impl_finite {
    ($t:ty { $($field:ident),* $(,)? }) => {
        impl $crate::numeric::finite::Finite for $t {
            fn is_finite(&self) -> bool {
                true $(&& $crate::numeric::finite::Finite::is_finite(&self.$field))*
            }
        }
    };
}

/// Serializes plot samples with single precision (7 significant digits, about half the text and
/// formatting time of f64), keeping f64 where single precision would overflow or underflow.
pub fn plot_samples<S: serde::Serializer>(v: &[f64], s: S) -> Result<S::Ok, S::Error> {
    use serde::ser::SerializeSeq;
    let mut seq = s.serialize_seq(Some(v.len()))?;
    for &x in v {
        let a = x.abs();
        if x == 0.0 || (1e-30..1e30).contains(&a) {
            seq.serialize_element(&(x as f32))?;
        } else {
            seq.serialize_element(&x)?;
        }
    }
    seq.end()
}
