//! A GET request's query string read as the same typed request its POST body would be:
//! `locus_points=300&t_h=650` becomes `{"locus": {"points": 300}, "params": {"t_h": 650}}`, and
//! every problem is named back by the key the client sent (`locus_points`, not `locus.points`).

use serde_json::{Map, Value};

use super::error::Problem;

/// Which query keys belong to which part of the body.
pub struct Shape {
    pub parts: &'static [Part],
}

/// A part of the body written in the query as `<prefix><field>`.
pub struct Part {
    pub prefix: &'static str,
    /// The part's key in the body.
    pub key: &'static str,
    /// Its fields: with an empty prefix only these keys are the part's (the rest are parameters).
    pub fields: &'static [&'static str],
}

/// Keys at the top of every body; any other key not claimed by a part is a parameter.
const TOP: &[&str] = &["preset"];

/// The query string as a JSON body, and the keys given more than once.
pub fn to_json(query: &str, shape: &Shape) -> (Value, Vec<Problem>) {
    let mut body = Map::new();
    let mut problems = Vec::new();
    let mut seen = Vec::new();
    for (k, v) in form_urlencoded::parse(query.as_bytes()) {
        let value = scalar(&v);
        if seen.contains(&k) {
            problems.push(Problem::new(k.as_ref(), value, "given more than once"));
            continue;
        }
        seen.push(k.clone());
        let (outer, inner) = match shape.parts.iter().find_map(|p| p.claims(&k)) {
            Some((part, field)) => (part, Some(field)),
            None if TOP.contains(&k.as_ref()) => (k.as_ref(), None),
            None => ("params", Some(k.as_ref())),
        };
        match inner {
            None => {
                body.insert(outer.to_string(), value);
            }
            Some(field) => {
                let part = body
                    .entry(outer.to_string())
                    .or_insert_with(|| Value::Object(Map::new()));
                if let Value::Object(m) = part {
                    m.insert(field.to_string(), value);
                }
            }
        }
    }
    (Value::Object(body), problems)
}

/// A query value as JSON: a number where it reads as one, else the text.
fn scalar(s: &str) -> Value {
    let t = s.trim();
    if let Ok(n) = t.parse::<u64>() {
        return Value::from(n);
    }
    if let Ok(n) = t.parse::<i64>() {
        return Value::from(n);
    }
    match t.parse::<f64>() {
        Ok(x) if x.is_finite() => Value::from(x),
        _ => Value::String(s.to_string()),
    }
}

impl Part {
    fn claims<'k>(&self, key: &'k str) -> Option<(&'static str, &'k str)> {
        let field = key.strip_prefix(self.prefix)?;
        (!self.prefix.is_empty() || self.fields.contains(&field)).then_some((self.key, field))
    }
}

/// The problems named by the query keys the client sent.
pub fn rename(problems: Vec<Problem>, shape: &Shape) -> Vec<Problem> {
    problems
        .into_iter()
        .map(|mut p| {
            for part in shape.parts {
                if let Some(rest) = p.field.strip_prefix(&format!("{}.", part.key)) {
                    p.field = format!("{}{rest}", part.prefix);
                    break;
                }
            }
            p
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    const LOCUS: Shape = Shape {
        parts: &[Part {
            prefix: "locus_",
            key: "locus",
            fields: &[],
        }],
    };

    #[test]
    fn query_keys_become_the_body_and_problems_get_their_keys_back() {
        let (v, p) = to_json(
            "preset=b10b&t_h=650&locus_points=300&locus_param=b_p&b=x%20y",
            &LOCUS,
        );
        assert!(p.is_empty());
        assert_eq!(
            v,
            json!({"preset": "b10b", "params": {"t_h": 650, "b": "x y"},
                   "locus": {"points": 300, "param": "b_p"}})
        );
        let renamed = rename(vec![Problem::new("locus.points", json!(1), "r")], &LOCUS);
        assert_eq!(renamed[0].field, "locus_points");
    }

    #[test]
    fn a_key_given_twice_is_a_problem() {
        let (_, p) = to_json("t_h=1&t_h=2", &LOCUS);
        assert_eq!(p[0].field, "t_h");
        assert_eq!(p[0].value, json!(2));
    }

    #[test]
    fn a_query_value_is_a_number_only_where_it_reads_as_a_finite_one() {
        assert_eq!(scalar(" 7 "), json!(7));
        assert_eq!(scalar("-7"), json!(-7));
        assert_eq!(scalar("2.5"), json!(2.5));
        for text in ["1e999", "-1e999", "inf", "NaN", "x"] {
            assert_eq!(scalar(text), json!(text), "{text}");
        }
    }
}
