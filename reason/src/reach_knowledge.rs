//! How far the scene oracle says a hazard can reach (`reach_m` in its evaluator answer):
//! a door by its leaf's width about the hinge, a chair by how far it rolls or is shoved
//! when its occupant stands up; objects that do not move get none.
//!
//! What an object states wins: a `reach_m` attribute, then a door's `leaf_width_m` (the
//! simulator sets it from the scenario's door shape) or a chair's `roll_m`. Otherwise the
//! oracle answers as a model looking at the image would, with typical sizes: an interior
//! door leaf is about 0.9 m wide; an office chair on castors pushed back by someone
//! standing up rolls about 1 m, one without castors is shoved about 0.5 m.

use lac_shared::report::MAX_REACH_M;
use lac_shared::{Annotation, normalize_label};

/// Reach of a door whose leaf width is not known: a typical interior door leaf.
pub const DOOR_LEAF_M: f32 = 0.9;
/// Reach of a chair on castors whose occupant stands up and pushes it back.
pub const ROLLING_CHAIR_M: f32 = 1.0;
/// Reach of a chair without castors shoved back by someone standing up.
pub const SHOVED_CHAIR_M: f32 = 0.5;

/// Attribute stating an object's reach outright, in metres.
pub const REACH_ATTRIBUTE: &str = "reach_m";
/// Attribute giving a door leaf's width, in metres.
pub const LEAF_WIDTH_ATTRIBUTE: &str = "leaf_width_m";
/// Attribute giving how far a chair rolls, in metres.
pub const ROLL_ATTRIBUTE: &str = "roll_m";

/// What kind of moving object a hazard is, by the words of its names.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Mover {
    Door,
    Chair,
}

fn has_word(label: &str, word: &str) -> bool {
    normalize_label(label).split(' ').any(|w| w == word || w.strip_suffix('s') == Some(word))
}

fn mover(object: &Annotation, hazard_label: &str) -> Option<Mover> {
    let named = |word: &str| has_word(&object.label, word) || has_word(hazard_label, word);
    // "chair" first: "a chair by the door" is a chair.
    if named("chair") {
        Some(Mover::Chair)
    } else if named("door") {
        Some(Mover::Door)
    } else {
        None
    }
}

/// A distance in metres from an attribute value, when it is one within 0..=5 m.
fn metres(object: &Annotation, key: &str) -> Option<f32> {
    let value: f32 =
        object.attributes.get(key)?.trim().trim_end_matches('m').trim().parse().ok()?;
    (value.is_finite() && (0.0..=MAX_REACH_M).contains(&value)).then_some(value)
}

fn attribute_is(object: &Annotation, key: &str, wanted: &str) -> bool {
    object.attributes.get(key).is_some_and(|v| v.trim().eq_ignore_ascii_case(wanted))
}

/// How far the hazard `hazard_label`, seen as `object`, can reach; `None` for an object
/// that does not move (a sign, a wet floor) or an open door (it has already swung).
pub fn reach_for(object: &Annotation, hazard_label: &str) -> Option<f32> {
    if let Some(stated) = metres(object, REACH_ATTRIBUTE) {
        return Some(stated);
    }
    match mover(object, hazard_label)? {
        Mover::Door if attribute_is(object, "state", "open") => None,
        Mover::Door => Some(metres(object, LEAF_WIDTH_ATTRIBUTE).unwrap_or(DOOR_LEAF_M)),
        Mover::Chair => Some(metres(object, ROLL_ATTRIBUTE).unwrap_or(
            if attribute_is(object, "wheels", "false") { SHOVED_CHAIR_M } else { ROLLING_CHAIR_M },
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn object(label: &str, attributes: &[(&str, &str)]) -> Annotation {
        Annotation {
            instance_id: 1,
            label: label.into(),
            attributes: attributes.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect(),
        }
    }

    #[test]
    fn doors_reach_their_leaf() {
        let door = object("closed door", &[("state", "closed"), ("leaf_width_m", "0.8")]);
        assert_eq!(reach_for(&door, "closed door"), Some(0.8));
        assert_eq!(reach_for(&object("closed door", &[]), "closed door"), Some(DOOR_LEAF_M));
        assert_eq!(reach_for(&object("door", &[("state", "ajar")]), "door"), Some(DOOR_LEAF_M));
        assert_eq!(reach_for(&object("door", &[("state", "open")]), "door"), None);
        assert_eq!(reach_for(&object("wooden doors", &[]), "wooden doors"), Some(DOOR_LEAF_M));
    }

    #[test]
    fn chairs_reach_their_roll() {
        let rolling = object("chair with a seated person", &[("wheels", "true")]);
        assert_eq!(reach_for(&rolling, "chair with a seated person"), Some(ROLLING_CHAIR_M));
        let fixed = object("chair", &[("occupied", "true"), ("wheels", "false")]);
        assert_eq!(reach_for(&fixed, "chair"), Some(SHOVED_CHAIR_M));
        let stated = object("occupied chair", &[("roll_m", "1.4 m")]);
        assert_eq!(reach_for(&stated, "occupied chair"), Some(1.4));
    }

    #[test]
    fn still_objects_reach_nothing_unless_they_say() {
        for (label, hazard) in [("danger sign", "danger sign"), ("wet floor", "wet floor")] {
            assert_eq!(reach_for(&object(label, &[]), hazard), None, "{label}");
        }
        assert_eq!(reach_for(&object("doorstop", &[]), "doorstop"), None, "whole words only");
        let cart = object("cart", &[("reach_m", "1.2")]);
        assert_eq!(reach_for(&cart, "cart"), Some(1.2));
        for bad in ["-1", "9", "far", "NaN"] {
            let door = object("closed door", &[("reach_m", bad), ("leaf_width_m", bad)]);
            assert_eq!(reach_for(&door, "closed door"), Some(DOOR_LEAF_M), "{bad}");
        }
    }
}
