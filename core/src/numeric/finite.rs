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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_complex_number_or_a_list_is_finite_only_with_every_part_finite() {
        // Through the trait: `Complex` has an inherent `is_finite` of its own, which a method
        // call would pick instead.
        let finite = |z: C64| Finite::is_finite(&z);
        assert!(finite(C64::new(1.0, -2.0)));
        assert!(!finite(C64::new(f64::NAN, 0.0)));
        assert!(!finite(C64::new(0.0, f64::INFINITY)));
        assert!(vec![1.0, 2.0].is_finite());
        assert!(!vec![1.0, f64::NAN].is_finite());
        assert!(vec![C64::new(1.0, 1.0), C64::new(-3.0, 0.5)].is_finite());
        assert!(!vec![C64::new(1.0, 1.0), C64::new(1.0, f64::NAN)].is_finite());
        assert!(Some(C64::new(1.0, 1.0)).is_finite() && None::<C64>.is_finite());
        assert!((1.0, C64::new(1.0, 1.0)).is_finite());
        assert!(!(1.0, C64::new(f64::INFINITY, 1.0)).is_finite());
        let map = |v: f64| std::collections::BTreeMap::from([("a", 1.0), ("b", v)]);
        assert!(map(2.0).is_finite() && !map(f64::NAN).is_finite());
    }

    #[test]
    fn plot_samples_are_single_precision_where_it_holds_them() {
        #[derive(serde::Serialize)]
        struct S(#[serde(serialize_with = "plot_samples")] Vec<f64>);
        let third = 1.0 / 3.0;
        let text =
            serde_json::to_string(&S(vec![0.0, third, -1.234567891e-35, 1.234567891e35, 1e39]))
                .unwrap();
        // 1/3 in f32 has 8 digits; what f32 cannot hold (below 1e-30, above 1e30) stays f64.
        assert_eq!(
            text,
            "[0.0,0.33333334,-1.234567891e-35,1.234567891e+35,1e+39]"
        );
    }
}
