//! The optional `reach_m` of an evaluated hazard: how far, in metres, the object can move
//! from where it is seen. Read from a number or a string with an optional unit
//! (`0.9`, `"0.9"`, `"0.9 m"`, `"90 cm"`); absent, `null` or a none word means not given.

use lac_shared::report::MAX_REACH_M;
use serde_json::Value;

use super::ParseError;

/// Field holding the reach (in entries, and by label in the parallel-maps shape).
pub const REACH: &str = "reach_m";

/// Words a model writes for "no reach given".
fn is_unknown(text: &str) -> bool {
    matches!(
        text.to_ascii_lowercase().as_str(),
        "" | "none" | "null" | "n/a" | "na" | "unknown" | "-"
    )
}

/// A number in metres from `text`: a decimal with an optional unit `m`, `meter(s)`,
/// `metre(s)` or `cm` (divided by 100), spaces between them allowed.
fn metres_of(text: &str) -> Option<f64> {
    let text = text.trim();
    let split = text
        .char_indices()
        .find(|(_, c)| !(c.is_ascii_digit() || matches!(c, '.' | '-' | '+' | 'e' | 'E')))
        .map_or(text.len(), |(i, _)| i);
    let (number, unit) = text.split_at(split);
    let value: f64 = number.trim().parse().ok()?;
    let scale = match unit.trim().to_ascii_lowercase().as_str() {
        "" | "m" | "meter" | "meters" | "metre" | "metres" => 1.0,
        "cm" => 0.01,
        _ => return None,
    };
    Some(value * scale)
}

/// The reach written at `field`, `None` when not given. A value that is not a distance is
/// an error naming `field`, and so is one outside 0..=[`MAX_REACH_M`] m, so a model can be
/// re-asked with it.
pub fn reach_value(value: Option<&Value>, field: &str) -> Result<Option<f32>, ParseError> {
    let metres = match value {
        None | Some(Value::Null) => return Ok(None),
        Some(Value::Number(n)) => n.as_f64(),
        Some(Value::String(s)) if is_unknown(s.trim()) => return Ok(None),
        Some(Value::String(s)) => metres_of(s),
        Some(_) => None,
    };
    let Some(metres) = metres else {
        return Err(ParseError::WrongType {
            field: field.into(),
            expected: "a distance in metres (0.9 or \"0.9 m\")",
        });
    };
    if !(metres.is_finite() && (0.0..=f64::from(MAX_REACH_M)).contains(&metres)) {
        return Err(ParseError::ReachOutOfRange { field: field.into(), value: metres });
    }
    Ok(Some(metres as f32))
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use serde_json::json;

    fn read(value: Value) -> Result<Option<f32>, ParseError> {
        reach_value(Some(&value), "reach_m")
    }

    #[test]
    fn numbers_strings_and_units() {
        assert_eq!(reach_value(None, "reach_m"), Ok(None));
        for (written, metres) in [
            (json!(0.9), 0.9),
            (json!(1), 1.0),
            (json!("0.9"), 0.9),
            (json!("0.9 m"), 0.9),
            (json!(" 0.9m "), 0.9),
            (json!("1.5 metres"), 1.5),
            (json!("2 meters"), 2.0),
            (json!("90 cm"), 0.9),
            (json!(0), 0.0),
            (json!(5), 5.0),
        ] {
            assert_eq!(read(written.clone()), Ok(Some(metres as f32)), "{written}");
        }
        for none in [json!(null), json!(""), json!("None"), json!("unknown"), json!("n/a")] {
            assert_eq!(read(none.clone()), Ok(None), "{none}");
        }
    }

    #[test]
    fn out_of_range_and_unreadable_values_name_the_field() {
        for bad in [json!(-0.1), json!(5.5), json!("6 m"), json!("-1 m"), json!("600 cm")] {
            assert!(
                matches!(read(bad.clone()), Err(ParseError::ReachOutOfRange { ref field, .. }) if field == "reach_m"),
                "{bad}"
            );
        }
        for bad in [json!("far"), json!("0.9 ft"), json!(true), json!([1]), json!({"m": 1})] {
            assert!(
                matches!(read(bad.clone()), Err(ParseError::WrongType { ref field, .. }) if field == "reach_m"),
                "{bad}"
            );
        }
    }

    proptest! {
        #[test]
        fn any_text_reads_or_fails_without_panicking(text in "(?s).{0,40}") {
            let _ = read(Value::String(text));
        }

        /// A distance written with any unit reads back as the same metres (to f32
        /// precision) when in range, and as an out-of-range error otherwise.
        #[test]
        fn written_distances_read_back(metres in -2.0f64..8.0, unit in 0usize..4, space in any::<bool>()) {
            let (suffix, scale) = [("", 1.0), ("m", 1.0), ("metres", 1.0), ("cm", 100.0)][unit];
            let gap = if space { " " } else { "" };
            let text = format!("{}{gap}{suffix}", metres * scale);
            let got = read(Value::String(text.clone()));
            let back = (metres * scale) / scale;
            if (0.0..=5.0).contains(&back) {
                let got = got.unwrap().unwrap();
                prop_assert!((f64::from(got) - metres).abs() < 1e-5, "{text} -> {got}");
            } else {
                let is_range_error = matches!(got, Err(ParseError::ReachOutOfRange { .. }));
                prop_assert!(is_range_error, "{}", text);
            }
        }
    }
}
