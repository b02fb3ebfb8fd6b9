//! Matching hazard labels from the reasoner to instance labels of a label image, by
//! normalised text. Rules, in order:
//! 1. exact: equal after normalisation (lower case, articles dropped, plurals singular);
//! 2. specialisation: every content word of the hazard appears in the instance label
//!    ("door" matches "closed door", "glass door");
//! 3. compound: a hazard "A with/on/holding... B" ("chair with a seated person") splits
//!    into parts; an instance matching a part by rule 1 or 2, or whose words all appear
//!    in the part ("person" in "seated person"), matches only if it touches, in the
//!    label image, an instance matching another part. So the occupied chair and its
//!    occupant match, and an empty chair elsewhere does not.

use std::collections::{BTreeSet, HashSet};

use lac_shared::normalize_label;

/// Words that carry no identity.
const STOPWORDS: &[&str] = &["a", "an", "the", "some", "of", "its", "their", "this", "that"];
/// Words that join two objects into one compound hazard.
const RELATIONS: &[&str] = &[
    "with", "on", "holding", "carrying", "near", "beside", "and", "in", "under", "behind", "next",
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

fn singular(word: &str) -> String {
    let irregular =
        [("people", "person"), ("men", "man"), ("women", "woman"), ("children", "child")];
    if let Some((_, s)) = irregular.iter().find(|(p, _)| *p == word) {
        return (*s).to_string();
    }
    if word.len() > 3 && word.ends_with("ies") {
        return format!("{}y", &word[..word.len() - 3]);
    }
    if word.len() > 3 && word.ends_with('s') && !word.ends_with("ss") && !word.ends_with("us") {
        return word[..word.len() - 1].to_string();
    }
    word.to_string()
}

/// The parts of a compound label (one part when there is no relation word).
pub fn compound_parts(label: &str) -> Vec<Vec<String>> {
    let mut parts = vec![Vec::new()];
    for w in content_words(label) {
        if RELATIONS.contains(&w.as_str()) || w == "to" {
            if parts.last().is_some_and(|p| !p.is_empty()) {
                parts.push(Vec::new());
            }
        } else if let Some(last) = parts.last_mut() {
            last.push(w);
        }
    }
    parts.retain(|p| !p.is_empty());
    parts
}

fn set(words: &[String]) -> BTreeSet<&str> {
    words.iter().map(String::as_str).collect()
}

/// How an instance label relates to a hazard label, without spatial context.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum TextMatch {
    /// Equal after normalisation.
    Exact,
    /// The instance is a more specific description of the hazard.
    Specialisation,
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
    let (hs, is) = (set(&h), set(&i));
    let parts = compound_parts(hazard);
    if parts.len() <= 1 && hs.is_subset(&is) {
        return Some(TextMatch::Specialisation);
    }
    if parts.len() >= 2 {
        // A compound whose every part is named by the instance is the instance itself.
        if parts.iter().all(|p| set(p).is_subset(&is)) {
            return Some(TextMatch::Specialisation);
        }
        for (k, part) in parts.iter().enumerate() {
            let ps = set(part);
            if ps.is_subset(&is) || is.is_subset(&ps) {
                return Some(TextMatch::Part(k));
            }
        }
    }
    None
}

/// Chooses which instances of a label image match `hazard`. `instances` are
/// `(id, label)`; `touching` holds unordered pairs of ids that share a pixel border.
/// Returns the matched ids with a confidence (1.0 exact, 0.9 specialisation, 0.8 compound).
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
        assert_eq!(
            compound_parts("chair with a seated person"),
            vec![vec!["chair"], vec!["seated", "person"]]
        );
    }

    #[test]
    fn exact_and_specialisation() {
        assert_eq!(text_match("closed door", "Closed  door"), Some(TextMatch::Exact));
        assert_eq!(text_match("door", "closed door"), Some(TextMatch::Specialisation));
        assert_eq!(text_match("closed door", "door"), None);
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
