//! Reading a request into its typed form by serde, naming every problem at once: a field serde
//! refuses is reported (its path, the value there, the reason), taken out, and the rest read
//! again, until the request parses. What the types accept is what the OpenAPI document says.

use serde::de::DeserializeOwned;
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
        let err = match serde_path_to_error::deserialize::<_, T>(&value) {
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
}
