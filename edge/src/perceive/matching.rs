//! Matching hazard labels from the reasoner to instance labels of a label image, by
//! normalised text. Labels are read as noun phrases ([`super::noun_phrase`]: the head is
//! the last noun before any trailing prepositional phrase). Rules, in order:
//! 1. exact: equal after normalisation (lower case, articles dropped, plurals singular);
//! 2. same head noun: the hazard and the instance have the same head noun and no
//!    contradicting modifiers. A modifier only the instance has is a specialisation
//!    ("door" matches "closed door"); one only the hazard has is a paraphrase ("wooden
//!    door", "the door of the office" match "door"). A different head never matches:
//!    "door" does not match "door frame", nor "chair" "chair leg", nor "open door"
//!    "closed door". A hazard may also name one part of a compound instance ("seated
//!    person" for "chair with a seated person");
//! 3. compound: a hazard "A with/on/holding... B" ("chair with a seated person") splits
//!    into parts; an instance whose phrase has a part's head noun (rule 2) matches only
//!    if it touches, in the label image, an instance matching another part. So the
//!    occupied chair and its occupant match, and an empty chair elsewhere does not.

use std::collections::HashSet;

use lac_shared::normalize_label;

use super::noun_phrase::{NounPhrase, singular};

/// Words that carry no identity.
const STOPWORDS: &[&str] = &["a", "an", "the", "some", "of", "its", "their", "this", "that"];
/// Words that join two objects into one compound hazard.
const RELATIONS: &[&str] = &[
    "with", "on", "holding", "carrying", "near", "beside", "and", "in", "under", "behind", "next",
    "to",
];

/// Content words of a label: the words of its normal form ([`normalize_label`]) split at
/// anything not alphanumeric, no stopwords, simple plurals made singular.
pub fn content_words(label: &str) -> Vec<String> {
    normalize_label(label)
        .split(|c: char| !c.is_alphanumeric())
        .filter(|w| !w.is_empty() && !STOPWORDS.contains(w))
        .map(singular)
        .collect()
}

/// The parts of a compound label as noun phrases, split at relation words (one part
/// when there is none; parts with no noun left are dropped).
pub fn compound_parts(label: &str) -> Vec<NounPhrase> {
    let normal = normalize_label(label);
    let mut parts = Vec::new();
    let mut current: Vec<&str> = Vec::new();
    let words = normal.split(|c: char| !c.is_alphanumeric()).filter(|w| !w.is_empty());
    for w in words.chain(std::iter::once("and")) {
        if RELATIONS.contains(&w) {
            parts.extend(NounPhrase::parse(&current.join(" ")));
            current.clear();
        } else {
            current.push(w);
        }
    }
    parts
}

/// How an instance label relates to a hazard label, without spatial context.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum TextMatch {
    /// Equal after normalisation.
    Exact,
    /// The instance is a more specific description of the hazard (it has every modifier
    /// the hazard has), or contains it as a part of a compound.
    Specialisation,
    /// Same head noun; the hazard has modifiers the instance does not ("wooden door"
    /// for "door").
    Paraphrase,
    /// The instance matches one part of a compound hazard (needs a touching partner).
    Part(usize),
}

/// Text-level match of `instance` against `hazard` (rules 1 and 2, and rule 3's part test).
pub fn text_match(hazard: &str, instance: &str) -> Option<TextMatch> {
    let (h, i) = (content_words(hazard), content_words(instance));
    if h.is_empty() || i.is_empty() {
        return None;
    }
    if h == i {
        return Some(TextMatch::Exact);
    }
    // A label with no noun before its first preposition ("on the floor") names nothing.
    NounPhrase::parse(hazard)?;
    NounPhrase::parse(instance)?;
    let (hazard_parts, instance_parts) = (compound_parts(hazard), compound_parts(instance));
    match hazard_parts.as_slice() {
        [] => None,
        [whole] => {
            let instance_head = instance_parts.first()?;
            if whole.same_object_as(instance_head) {
                let specific = whole.modifiers.iter().all(|m| instance_head.modifiers.contains(m));
                Some(if specific { TextMatch::Specialisation } else { TextMatch::Paraphrase })
            } else if instance_parts[1..].iter().any(|p| whole.same_object_as(p)) {
                Some(TextMatch::Specialisation)
            } else {
                None
            }
        }
        parts => {
            // A compound whose every part the instance names is the instance itself.
            if parts.iter().all(|p| instance_parts.iter().any(|q| p.same_object_as(q))) {
                return Some(TextMatch::Specialisation);
            }
            let [instance_head] = instance_parts.as_slice() else { return None };
            parts.iter().position(|p| p.same_object_as(instance_head)).map(TextMatch::Part)
        }
    }
}

/// Chooses which instances of a label image match `hazard`. `instances` are
/// `(id, label)`; `touching` holds unordered pairs of ids that share a pixel border.
/// Returns the matched ids with a confidence (1.0 exact, 0.9 specialisation, 0.85
/// paraphrase, 0.8 compound).
pub fn match_instances(
    hazard: &str,
    instances: &[(u16, &str)],
    touching: &HashSet<(u16, u16)>,
) -> Vec<(u16, f32)> {
    let mut direct = Vec::new();
    let mut parts: Vec<(u16, usize)> = Vec::new();
    for &(id, label) in instances {
        match text_match(hazard, label) {
            Some(TextMatch::Exact) => direct.push((id, 1.0)),
            Some(TextMatch::Specialisation) => direct.push((id, 0.9)),
            Some(TextMatch::Paraphrase) => direct.push((id, 0.85)),
            Some(TextMatch::Part(k)) => parts.push((id, k)),
            None => {}
        }
    }
    let touches = |a: u16, b: u16| touching.contains(&(a.min(b), a.max(b)));
    let mut out = direct.clone();
    for &(id, k) in &parts {
        // A part instance needs a touching instance of another part, or of the whole.
        let partnered = parts.iter().any(|&(other, ok)| ok != k && touches(id, other))
            || direct.iter().any(|&(other, _)| touches(id, other));
        if partnered && !out.iter().any(|&(o, _)| o == id) {
            out.push((id, 0.8));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn words_are_normalised() {
        assert_eq!(content_words("The  Closed Doors"), vec!["closed", "door"]);
        assert_eq!(content_words("two people"), vec!["two", "person"]);
        assert_eq!(content_words("wet-floor sign"), vec!["wet", "floor", "sign"]);
        let parts = compound_parts("chair with a seated person");
        let heads: Vec<(&[String], &str)> =
            parts.iter().map(|p| (p.modifiers.as_slice(), p.head.as_str())).collect();
        assert_eq!(heads, vec![(&[][..], "chair"), (&["seated".to_string()][..], "person")]);
    }

    #[test]
    fn exact_and_specialisation() {
        assert_eq!(text_match("closed door", "Closed  door"), Some(TextMatch::Exact));
        assert_eq!(text_match("door", "closed door"), Some(TextMatch::Specialisation));
        assert_eq!(text_match("closed door", "door"), Some(TextMatch::Paraphrase));
        assert_eq!(text_match("danger sign", "desk"), None);
    }

    #[test]
    fn compound_matches_the_chair_and_its_occupant_but_not_every_chair() {
        let instances =
            [(1, "chair"), (2, "seated person"), (3, "chair"), (4, "desk"), (5, "person")];
        // 1 and 2 touch (the person sits on chair 1); 3 is an empty chair; 5 stands apart.
        let touching: HashSet<(u16, u16)> = [(1, 2), (3, 4)].into_iter().collect();
        let mut got = match_instances("chair with a seated person", &instances, &touching);
        got.sort_by_key(|m| m.0);
        assert_eq!(got.iter().map(|m| m.0).collect::<Vec<_>>(), vec![1, 2]);
        // The simulator may name the occupied chair with the compound itself.
        let instances = [(7, "chair with a seated person"), (8, "person"), (9, "chair")];
        let touching: HashSet<(u16, u16)> = [(7, 8)].into_iter().collect();
        let mut got = match_instances("chair with a seated person", &instances, &touching);
        got.sort_by_key(|m| m.0);
        assert_eq!(got, vec![(7, 1.0), (8, 0.8)]);
    }
}
