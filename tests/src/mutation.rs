//! Random mutations of JSON documents for the fuzz tests (`fuzz_configs`, `fuzz_documents`):
//! a mutation puts a wrong value at one path of a document — a negative, zero, NaN, ±∞, 1e300,
//! 1e-300, a string, null, a boolean, an empty array or object, a deep nesting, a scaled or
//! integer value — or deletes a key or adds an unknown one; [`check_refusal`] states what a
//! refusal must say.

use serde_json::{json, Value};

/// How many mutation kinds [`mutate`] knows (draw `kind` in `0..KINDS`; 16 and up rescale
/// the value by 0.9–1.1).
pub const KINDS: u8 = 18;

/// Every path (object keys, array indices) of a JSON value, parents before children.
pub fn paths(v: &Value, prefix: Vec<Value>, out: &mut Vec<Vec<Value>>) {
    match v {
        Value::Object(m) => {
            for (k, c) in m {
                let mut p = prefix.clone();
                p.push(json!(k));
                out.push(p.clone());
                paths(c, p, out);
            }
        }
        Value::Array(a) => {
            for (i, c) in a.iter().enumerate() {
                let mut p = prefix.clone();
                p.push(json!(i));
                out.push(p.clone());
                paths(c, p, out);
            }
        }
        _ => {}
    }
}

pub fn get_mut<'a>(v: &'a mut Value, path: &[Value]) -> Option<&'a mut Value> {
    let mut cur = v;
    for k in path {
        cur = match k {
            Value::String(s) => cur.get_mut(s.as_str())?,
            Value::Number(n) => cur.get_mut(n.as_u64()? as usize)?,
            _ => return None,
        };
    }
    Some(cur)
}

/// Applies mutation `kind` with random number `r` ∈ [0, 1) at `path`; returns whether a
/// numeric leaf received a number (so that the refusal must state a valid range).
pub fn mutate(doc: &mut Value, path: &[Value], kind: u8, r: f64) -> bool {
    let (parent, last) = path.split_at(path.len() - 1);
    if kind == 11 {
        if let (Some(Value::Object(m)), Value::String(k)) = (get_mut(doc, parent), &last[0]) {
            m.remove(k);
        }
        return false;
    }
    if kind == 12 {
        if let Some(Value::Object(m)) = get_mut(doc, parent) {
            m.insert(format!("unexpected_{}", (r * 1000.0) as u32), json!(1.0));
        }
        return false;
    }
    let Some(v) = get_mut(doc, path) else {
        return false;
    };
    let x = v.as_f64();
    let numeric = x.is_some();
    let x = x.unwrap_or(1.0);
    *v = match kind {
        0 => json!(-(x.abs()) - 1.0 - r),
        1 => json!(0.0),
        2 => json!("@NAN@"),
        3 => json!("@INF@"),
        4 => json!(1e300),
        5 => json!(1e-300),
        6 => json!("abc"),
        7 => Value::Null,
        8 => json!(true),
        9 => json!([]),
        10 => json!({}),
        13 => {
            let mut n = v.clone();
            for _ in 0..200 {
                n = json!([n]);
            }
            n
        }
        14 => json!(x * (3.0 * r - 0.5)),
        15 => json!((r * 200.0).floor() - 50.0),
        _ => json!(x * (0.9 + 0.2 * r)),
    };
    numeric && matches!(kind, 0 | 1 | 4 | 5 | 14 | 15)
}

pub fn render(doc: &Value) -> String {
    serde_json::to_string_pretty(doc)
        .unwrap()
        .replace("\"@NAN@\"", "NaN")
        .replace("\"@INF@\"", "Infinity")
}

/// A refusal: one line, naming a field and what is wrong with it ("… = value … is invalid …",
/// "… is missing", "… is an unknown field", "… is not a known value", "malformed JSON inside
/// `field`"); when the only mutation
/// put a number into a numeric field, the message states the field's valid range.
pub fn check_refusal(msg: &str, numeric_leaf_out_of_range: bool) {
    assert!(!msg.contains('\n'), "multi-line message: {msg}");
    assert!(
        [
            " is invalid",
            " is missing",
            " is an unknown field",
            " is not a known value",
            // A NaN elsewhere makes the document malformed JSON before the field is read.
            "malformed JSON inside `",
        ]
        .iter()
        .any(|k| msg.contains(k)),
        "message does not name the field and what is wrong: {msg}"
    );
    assert!(!msg.contains("panicked"));
    // A number out of range states its range; a wrong type or shape states what is expected;
    // a missing field says it is required; an unknown field lists the known ones.
    assert!(
        msg.contains("valid range")
            || msg.contains("expected")
            || msg.contains("is required")
            || msg.contains("known fields"),
        "message does not state what is valid: {msg}"
    );
    if numeric_leaf_out_of_range {
        assert!(
            msg.contains("valid range"),
            "a refused number must get its range: {msg}"
        );
    }
}

/// Applies the `picks` (path index, kind, random number) to `doc`; returns whether the only
/// mutation put a number into a numeric field (then a refusal must state the range).
pub fn apply(doc: &mut Value, picks: &[(usize, u8, f64)]) -> bool {
    let mut all = Vec::new();
    paths(doc, vec![], &mut all);
    let mut numeric = false;
    for &(i, kind, r) in picks {
        if all.is_empty() {
            break;
        }
        let p = all[i % all.len()].clone();
        numeric |= mutate(doc, &p, kind, r);
    }
    numeric && picks.len() == 1
}
