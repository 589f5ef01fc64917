//! Reading a request into its typed form by serde, naming every problem at once: a field serde
//! refuses is reported (its path, the value there, the reason), taken out, and the rest read
//! again, until the request parses. What the types accept is what the OpenAPI document says: a
//! struct only from an object (serde alone would also fill one from an array, field by field in
//! order, which no schema describes).

use serde::de::{self, DeserializeOwned, DeserializeSeed, Deserializer, Unexpected, Visitor};
use serde_json::{Map, Value};
use serde_path_to_error::Segment;

use super::error::{ApiError, Problem};

/// More problems than this in one request are not read further.
const MAX_PROBLEMS: usize = 64;

/// The body as a JSON object, or 400.
pub fn json_object(bytes: &[u8]) -> Result<Value, ApiError> {
    let value: Value = serde_json::from_slice(bytes)
        .map_err(|e| ApiError::BadRequest(format!("the body is not valid JSON: {e}")))?;
    if !value.is_object() {
        return Err(ApiError::BadRequest(
            "the body must be a JSON object".into(),
        ));
    }
    Ok(value)
}

/// `value` read as `T`, with every field serde refused; `None` when what is left cannot make a
/// `T` (a required field missing or refused).
pub fn read<T: DeserializeOwned>(mut value: Value) -> (Option<T>, Vec<Problem>) {
    let mut problems = Vec::new();
    // Per array (by its path's name), the original indices of the elements taken out.
    let mut taken: Vec<(String, Vec<usize>)> = Vec::new();
    while problems.len() < MAX_PROBLEMS {
        let err = match serde_path_to_error::deserialize::<_, T>(Strict(&value)) {
            Ok(t) => return (Some(t), problems),
            Err(e) => e,
        };
        let mut path: Vec<Segment> = err.path().iter().cloned().collect();
        let reason = err.into_inner().to_string();
        if let Some(field) = between(&reason, "missing field `", "`") {
            path.push(Segment::Map { key: field });
            let name = name(&path, &taken);
            // Reported once: a required field refused above is missing now.
            if !problems.iter().any(|p: &Problem| p.field == name) {
                problems.push(Problem::new(name, Value::Null, "is required"));
            }
            return (None, problems);
        }
        let field = name(&path, &taken);
        match take(&mut value, &path, &mut taken) {
            Some(v) => problems.push(Problem::new(field, v, friendly(&reason))),
            None => {
                problems.push(Problem::new(field, Value::Null, friendly(&reason)));
                return (None, problems);
            }
        }
    }
    (None, problems)
}

/// `value` read as `T` strictly (as `read` reads it) but without the path of what is refused:
/// serde's reason alone, which names an unknown field or choice. For a part of a request read on
/// its own, where tracking the path would compile a second reader of every type it holds.
pub fn read_plain<T: DeserializeOwned>(value: &Value) -> Result<T, String> {
    T::deserialize(Strict(value)).map_err(|e| friendly(&e.to_string()))
}

/// A JSON value read as serde_json reads it, except that a struct is only ever read from an object.
struct Strict<'a>(&'a Value);

/// An object's entries, each value read strictly.
struct Fields<'a> {
    entries: serde_json::map::Iter<'a>,
    value: Option<&'a Value>,
}

impl<'de> de::MapAccess<'de> for Fields<'de> {
    type Error = serde_json::Error;

    fn next_key_seed<K: DeserializeSeed<'de>>(
        &mut self,
        seed: K,
    ) -> Result<Option<K::Value>, Self::Error> {
        let Some((key, value)) = self.entries.next() else {
            return Ok(None);
        };
        self.value = Some(value);
        seed.deserialize(de::value::BorrowedStrDeserializer::new(key))
            .map(Some)
    }

    fn next_value_seed<V: DeserializeSeed<'de>>(
        &mut self,
        seed: V,
    ) -> Result<V::Value, Self::Error> {
        let value = self
            .value
            .take()
            .ok_or_else(|| de::Error::custom("a value read before its key"))?;
        seed.deserialize(Strict(value))
    }

    fn size_hint(&self) -> Option<usize> {
        Some(self.entries.len())
    }
}

/// An array's elements, each read strictly.
struct Elements<'a>(std::slice::Iter<'a, Value>);

impl<'de> de::SeqAccess<'de> for Elements<'de> {
    type Error = serde_json::Error;

    fn next_element_seed<T: DeserializeSeed<'de>>(
        &mut self,
        seed: T,
    ) -> Result<Option<T::Value>, Self::Error> {
        self.0
            .next()
            .map(|v| seed.deserialize(Strict(v)))
            .transpose()
    }

    fn size_hint(&self) -> Option<usize> {
        Some(self.0.len())
    }
}

/// What serde calls a JSON value in its "invalid type" errors.
fn unexpected(value: &Value) -> Unexpected<'_> {
    match value {
        Value::Null => Unexpected::Unit,
        Value::Bool(b) => Unexpected::Bool(*b),
        Value::Number(n) => match (n.as_u64(), n.as_i64()) {
            (Some(u), _) => Unexpected::Unsigned(u),
            (None, Some(i)) => Unexpected::Signed(i),
            _ => Unexpected::Float(n.as_f64().unwrap_or(f64::NAN)),
        },
        Value::String(s) => Unexpected::Str(s),
        Value::Array(_) => Unexpected::Seq,
        Value::Object(_) => Unexpected::Map,
    }
}

/// Scalars are read by serde_json's own reader, which does not recurse.
macro_rules! scalars {
    ($($method:ident),* $(,)?) => {$(
        fn $method<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Self::Error> {
            self.0.$method(visitor)
        }
    )*};
}

/// Integers: a number written with a fraction of zero (`53.0`, which JSON Schema counts as the
/// integer 53) read as the integer, when it is one exactly (|x| ≤ 2⁵³); anything else as serde
/// reads it, refused with its reason.
macro_rules! integers {
    ($($method:ident),* $(,)?) => {$(
        fn $method<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Self::Error> {
            match whole(self.0) {
                Some(n) => n.$method(visitor),
                None => self.0.$method(visitor),
            }
        }
    )*};
}

/// `value` as an integer when it is a float with no fraction that one represents exactly.
fn whole(value: &Value) -> Option<Value> {
    const EXACT: f64 = 9_007_199_254_740_992.0; // 2⁵³
    let Value::Number(n) = value else { return None };
    if n.is_i64() || n.is_u64() {
        return None;
    }
    let x = n.as_f64()?;
    (x.fract() == 0.0 && x.abs() <= EXACT).then(|| {
        if x < 0.0 {
            Value::from(x as i64)
        } else {
            Value::from(x as u64)
        }
    })
}

impl<'de> Deserializer<'de> for Strict<'de> {
    type Error = serde_json::Error;

    fn deserialize_any<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Self::Error> {
        match self.0 {
            Value::Object(map) => visitor.visit_map(Fields {
                entries: map.iter(),
                value: None,
            }),
            Value::Array(items) => visitor.visit_seq(Elements(items.iter())),
            scalar => scalar.deserialize_any(visitor),
        }
    }

    fn deserialize_struct<V: Visitor<'de>>(
        self,
        _name: &'static str,
        _fields: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, Self::Error> {
        match self.0 {
            Value::Object(_) => self.deserialize_any(visitor),
            other => Err(de::Error::invalid_type(unexpected(other), &visitor)),
        }
    }

    fn deserialize_map<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Self::Error> {
        self.deserialize_any(visitor)
    }

    fn deserialize_seq<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Self::Error> {
        self.deserialize_any(visitor)
    }

    fn deserialize_tuple<V: Visitor<'de>>(
        self,
        _len: usize,
        visitor: V,
    ) -> Result<V::Value, Self::Error> {
        self.deserialize_any(visitor)
    }

    fn deserialize_tuple_struct<V: Visitor<'de>>(
        self,
        _name: &'static str,
        _len: usize,
        visitor: V,
    ) -> Result<V::Value, Self::Error> {
        self.deserialize_any(visitor)
    }

    fn deserialize_option<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Self::Error> {
        match self.0 {
            Value::Null => visitor.visit_none(),
            _ => visitor.visit_some(self),
        }
    }

    fn deserialize_newtype_struct<V: Visitor<'de>>(
        self,
        _name: &'static str,
        visitor: V,
    ) -> Result<V::Value, Self::Error> {
        visitor.visit_newtype_struct(self)
    }

    fn deserialize_unit_struct<V: Visitor<'de>>(
        self,
        name: &'static str,
        visitor: V,
    ) -> Result<V::Value, Self::Error> {
        self.0.deserialize_unit_struct(name, visitor)
    }

    fn deserialize_enum<V: Visitor<'de>>(
        self,
        name: &'static str,
        variants: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, Self::Error> {
        self.0.deserialize_enum(name, variants, visitor)
    }

    fn deserialize_ignored_any<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Self::Error> {
        visitor.visit_unit()
    }

    integers!(
        deserialize_i8,
        deserialize_i16,
        deserialize_i32,
        deserialize_i64,
        deserialize_i128,
        deserialize_u8,
        deserialize_u16,
        deserialize_u32,
        deserialize_u64,
        deserialize_u128,
    );

    scalars!(
        deserialize_bool,
        deserialize_f32,
        deserialize_f64,
        deserialize_char,
        deserialize_str,
        deserialize_string,
        deserialize_bytes,
        deserialize_byte_buf,
        deserialize_unit,
        deserialize_identifier,
    );
}

/// The text between `start` and the next `end` in `s`.
fn between(s: &str, start: &str, end: &str) -> Option<String> {
    let rest = &s[s.find(start)? + start.len()..];
    Some(rest[..rest.find(end)?].to_string())
}

/// A field's name as the client wrote it: keys joined by dots, array elements as `[i]` (the index
/// in the request as sent); a parameter is named by its name alone (`t_h`, not `params.t_h`).
fn name(path: &[Segment], taken: &[(String, Vec<usize>)]) -> String {
    let mut out = String::new();
    for seg in path {
        match seg {
            Segment::Map { key } => {
                if !out.is_empty() {
                    out.push('.');
                }
                out.push_str(key);
            }
            Segment::Seq { index } => {
                let removed = taken.iter().find(|(p, _)| *p == out).map(|(_, r)| r);
                out.push_str(&format!("[{}]", original_index(*index, removed)));
            }
            Segment::Enum { .. } | Segment::Unknown => {}
        }
    }
    match out.strip_prefix("params.") {
        Some(param) => param.to_string(),
        None if out.is_empty() => "body".into(),
        None => out,
    }
}

/// The index in the array as sent of what is now at `index`, `removed` (sorted) having been taken.
fn original_index(index: usize, removed: Option<&Vec<usize>>) -> usize {
    let mut i = index;
    for &r in removed.into_iter().flatten() {
        if r <= i {
            i += 1;
        }
    }
    i
}

/// Takes the value at `path` out of `root`; `None` when there is nothing there to take.
fn take(
    root: &mut Value,
    path: &[Segment],
    taken: &mut Vec<(String, Vec<usize>)>,
) -> Option<Value> {
    let (last, parents) = path.split_last()?;
    let mut at = root;
    for seg in parents {
        at = match seg {
            Segment::Map { key } => at.as_object_mut()?.get_mut(key)?,
            Segment::Seq { index } => at.as_array_mut()?.get_mut(*index)?,
            Segment::Enum { .. } | Segment::Unknown => return None,
        };
    }
    match last {
        Segment::Map { key } => at
            .as_object_mut()
            .and_then(|m: &mut Map<String, Value>| m.remove(key)),
        Segment::Seq { index } => {
            let arr = at.as_array_mut()?;
            (*index < arr.len()).then_some(())?;
            let array_name = name(parents, taken);
            let original = {
                let removed = taken.iter().find(|(p, _)| *p == array_name).map(|(_, r)| r);
                original_index(*index, removed)
            };
            match taken.iter_mut().find(|(p, _)| *p == array_name) {
                Some((_, r)) => {
                    r.push(original);
                    r.sort_unstable();
                }
                None => taken.push((array_name, vec![original])),
            }
            Some(arr.remove(*index))
        }
        Segment::Enum { .. } | Segment::Unknown => None,
    }
}

/// serde's reason in the API's words where it has a plainer one.
fn friendly(reason: &str) -> String {
    let got = || between(reason, ": ", ", expected").unwrap_or_default();
    if reason.starts_with("invalid type") || reason.starts_with("invalid value") {
        let expected = reason.rsplit(", expected ").next().unwrap_or("");
        let what = match expected {
            "f64" | "f32" => "a number",
            "usize" | "u64" | "u32" | "u16" | "u8" => "a whole number, 0 or more",
            "a string" | "a borrowed string" => "a string",
            "a boolean" => "true or false",
            e if e.starts_with("struct ") || e.starts_with("a map") => "an object",
            e if e.starts_with("a sequence") => "a list",
            _ => return reason.to_string(),
        };
        return format!("must be {what} (got {})", got());
    }
    if let Some(field) = between(reason, "unknown field `", "`") {
        let known: Vec<String> = reason
            .split('`')
            .skip(3)
            .step_by(2)
            .map(str::to_string)
            .collect();
        return if known.is_empty() {
            format!("unknown field '{field}'")
        } else {
            format!("unknown field '{field}' (known: {})", known.join(", "))
        };
    }
    if let Some(variant) = between(reason, "unknown variant `", "`") {
        let known: Vec<String> = reason
            .split('`')
            .skip(3)
            .step_by(2)
            .map(str::to_string)
            .collect();
        return format!("'{variant}' is not one of {}", known.join(", "));
    }
    reason.to_string()
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Deserialize;
    use serde_json::json;

    #[derive(Deserialize, Debug, PartialEq)]
    #[serde(deny_unknown_fields)]
    struct Inner {
        a: Option<f64>,
        list: Option<Vec<u32>>,
    }

    #[derive(Deserialize, Debug, PartialEq)]
    #[serde(deny_unknown_fields)]
    struct Outer {
        name: String,
        #[serde(default)]
        inner: Option<Inner>,
        #[serde(default)]
        params: std::collections::BTreeMap<crate::model::ParamName, f64>,
    }

    fn fields(p: &[Problem]) -> Vec<&str> {
        p.iter().map(|p| p.field.as_str()).collect()
    }

    #[derive(Deserialize, Debug, PartialEq)]
    struct Whole {
        n: Option<u64>,
        i: Option<i32>,
        x: Option<f64>,
    }

    #[test]
    fn a_number_with_a_zero_fraction_is_an_integer_when_one_holds_it_exactly() {
        let read_one = |v: Value| read::<Whole>(v);
        let (t, p) = read_one(json!({"n": 53.0, "i": -7.0, "x": 2}));
        assert!(p.is_empty(), "{p:?}");
        assert_eq!(
            t.unwrap(),
            Whole {
                n: Some(53),
                i: Some(-7),
                x: Some(2.0)
            }
        );
        // 2⁵³ is the largest a double holds with every integer below it; past it, refused.
        let (t, p) = read_one(json!({"n": 9_007_199_254_740_992.0_f64}));
        assert!(p.is_empty(), "{p:?}");
        assert_eq!(t.unwrap().n, Some(9_007_199_254_740_992));
        for bad in [
            json!({"n": 18_014_398_509_481_984.0_f64}),
            json!({"n": 53.5}),
            json!({"n": -3.0}),
            json!({"i": 0.25}),
            json!({"i": 3_000_000_000.0_f64}),
        ] {
            let (_, p) = read_one(bad.clone());
            assert_eq!(p.len(), 1, "{bad}: {p:?}");
        }
        assert_eq!(whole(&json!(4)), None, "an integer stays as it is");
        assert_eq!(whole(&json!(-0.0)), Some(json!(0)));
        assert_eq!(whole(&json!("4")), None);
    }

    #[test]
    fn every_refused_field_is_named_and_the_rest_still_reads() {
        let v = json!({"name": "x", "zz": 1, "inner": {"a": "hot", "b": 2}, "params": {"t_h": "x", "q": 1, "b": 3}});
        let (t, p) = read::<Outer>(v);
        let t = t.unwrap();
        let mut f = fields(&p);
        f.sort();
        assert_eq!(f, ["inner.a", "inner.b", "q", "t_h", "zz"]);
        assert_eq!(t.params.len(), 1);
        assert_eq!(
            p.iter().find(|p| p.field == "t_h").unwrap().value,
            json!("x")
        );
        assert_eq!(
            p.iter().find(|p| p.field == "inner.a").unwrap().reason,
            "must be a number (got string \"hot\")"
        );
        assert!(
            p.iter()
                .find(|p| p.field == "zz")
                .unwrap()
                .reason
                .contains("known: name, inner, params")
        );
    }

    #[test]
    fn array_elements_are_named_by_their_index_as_sent() {
        let v = json!({"name": "x", "inner": {"list": [1, "a", 2, -3, "b"]}});
        let (t, p) = read::<Outer>(v);
        assert_eq!(
            fields(&p),
            ["inner.list[1]", "inner.list[3]", "inner.list[4]"]
        );
        assert_eq!(t.unwrap().inner.unwrap().list.unwrap(), [1, 2]);
    }

    #[test]
    fn a_struct_is_read_only_from_an_object() {
        #[derive(Deserialize, Debug, Default)]
        #[serde(deny_unknown_fields, default)]
        struct Options {
            a: f64,
            b: f64,
        }
        #[derive(Deserialize, Debug)]
        #[serde(deny_unknown_fields)]
        struct Body {
            #[serde(default)]
            options: Option<Options>,
            #[serde(default)]
            list: Vec<Options>,
        }
        for (body, field) in [
            (json!({"options": []}), "options"),
            (json!({"options": [1.0, 2.0]}), "options"),
            (json!({"list": [{"a": 1.0}, [2.0]]}), "list[1]"),
        ] {
            let (_, p) = read::<Body>(body.clone());
            assert_eq!(fields(&p), [field], "{body}");
            assert!(p[0].reason.contains("must be an object"), "{}", p[0].reason);
        }
        let (t, p) = read::<Body>(json!({"options": {"b": 2}, "list": [{}], "zz": null}));
        assert_eq!(fields(&p), ["zz"]);
        let t = t.unwrap();
        assert_eq!((t.options.unwrap().b, t.list.len()), (2.0, 1));
        assert!(
            read::<Body>(json!({"options": null}))
                .0
                .unwrap()
                .options
                .is_none()
        );
    }

    #[test]
    fn a_missing_or_refused_required_field_is_named_once() {
        let (t, p) = read::<Outer>(json!({"inner": {}}));
        assert!(t.is_none());
        assert_eq!(fields(&p), ["name"]);
        assert_eq!(p[0].reason, "is required");
        let (t, p) = read::<Outer>(json!({"name": 5}));
        assert!(t.is_none());
        assert_eq!(fields(&p), ["name"]);
        assert_eq!(p[0].value, json!(5));
    }

    #[test]
    fn at_most_the_problem_cap_is_named() {
        let body: Map<String, Value> = (0..MAX_PROBLEMS + 6)
            .map(|i| (format!("z{i:02}"), json!(i)))
            .chain([("name".to_string(), json!("x"))])
            .collect();
        let (t, p) = read::<Outer>(Value::Object(body));
        assert!(t.is_none(), "past the cap the rest is not read");
        assert_eq!(p.len(), MAX_PROBLEMS);
    }

    #[test]
    fn a_refused_type_is_said_in_plain_words_with_what_was_sent() {
        #[derive(Deserialize, Debug)]
        #[serde(deny_unknown_fields)]
        #[allow(dead_code)]
        struct Kinds {
            count: Option<u32>,
            label: Option<String>,
            on: Option<bool>,
            list: Option<Vec<f64>>,
            signed: Option<i32>,
            inner: Option<Inner>,
        }
        let reason = |body: Value| {
            let (_, p) = read::<Kinds>(body.clone());
            assert_eq!(p.len(), 1, "{body}: {p:?}");
            p[0].reason.clone()
        };
        let cases = [
            (
                json!({"count": "a"}),
                "must be a whole number, 0 or more (got string \"a\")",
            ),
            (json!({"label": 5}), "must be a string (got integer `5`)"),
            (json!({"on": 1}), "must be true or false (got integer `1`)"),
            (json!({"list": 2}), "must be a list (got integer `2`)"),
            (
                json!({"inner": true}),
                "must be an object (got boolean `true`)",
            ),
            // No plainer word for an i32: serde's reason as it is.
            (
                json!({"signed": "a"}),
                "invalid type: string \"a\", expected i32",
            ),
            // A struct refused by what it was sent, whatever the kind of number.
            (json!({"inner": -5}), "must be an object (got integer `-5`)"),
            (
                json!({"inner": u64::MAX}),
                "must be an object (got integer `18446744073709551615`)",
            ),
            (
                json!({"inner": 0.5}),
                "must be an object (got floating point `0.5`)",
            ),
        ];
        for (body, want) in cases {
            assert_eq!(reason(body.clone()), want, "{body}");
        }
    }

    #[test]
    fn a_body_that_is_not_the_struct_is_named_body() {
        let (t, p) = read::<Outer>(json!(5));
        assert!(t.is_none());
        assert_eq!(fields(&p), ["body"]);
    }

    #[test]
    fn elements_refused_in_two_arrays_are_each_named_by_their_own_index() {
        #[derive(Deserialize, Debug)]
        #[serde(deny_unknown_fields)]
        struct Two {
            a: Vec<u32>,
            b: Vec<u32>,
        }
        let (t, p) = read::<Two>(json!({"a": ["x", 1], "b": [1, "y", "z", 2]}));
        assert_eq!(fields(&p), ["a[0]", "b[1]", "b[2]"]);
        let t = t.unwrap();
        assert_eq!((t.a, t.b), (vec![1], vec![1, 2]));
    }

    #[test]
    fn take_takes_only_what_is_there() {
        let seq = |index| Segment::Seq { index };
        let mut taken = Vec::new();
        let mut v = json!([1, 2]);
        assert_eq!(take(&mut v, &[seq(2)], &mut taken), None);
        assert_eq!(take(&mut v, &[], &mut taken), None);
        assert!(taken.is_empty());
        assert_eq!(take(&mut v, &[seq(1)], &mut taken), Some(json!(2)));
        assert_eq!(v, json!([1]));
        assert_eq!(taken, [("body".to_string(), vec![1])]);
    }

    #[test]
    fn an_integer_is_not_made_whole_again() {
        for n in [json!(4), json!(-4), json!(u64::MAX), json!(i64::MIN)] {
            assert_eq!(whole(&n), None, "{n}");
        }
    }
}
