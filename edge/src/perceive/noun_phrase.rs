//! The head noun and modifiers of an English noun phrase used as an object label, and
//! which modifiers contradict each other, so the label matcher can tell a paraphrase
//! ("wooden door" for "door") from a different object ("door frame").
//!
//! Head-noun rule: the phrase is cut before its first preposition or relation word
//! ("door of the office", "chair with a seated person"); articles and determiners are
//! dropped, plurals made singular; the last word left is the head noun and the words
//! before it are its modifiers. English noun compounds put the head last, so "door
//! frame" is a frame and "chair leg" a leg, while "office chair" is a chair.

use lac_shared::normalize_label;

/// Words that carry no identity (articles, determiners, possessives).
const DETERMINERS: &[&str] =
    &["a", "an", "the", "some", "its", "their", "this", "that", "these", "those", "his", "her"];

/// Words that start a trailing phrase qualifying the head: prepositions and the relation
/// words of compound hazards ("person holding a box").
const PHRASE_BREAKS: &[&str] = &[
    "of", "with", "on", "holding", "carrying", "near", "beside", "and", "in", "under", "behind",
    "next", "to", "for", "at", "from", "by", "into", "onto", "against", "inside", "outside",
    "over", "across", "along", "between", "toward", "towards", "without", "within", "above",
    "below", "around", "or",
];

/// Groups of mutually exclusive modifiers: each group lists senses, each sense the words
/// that mean it. Two modifiers of one group but different senses contradict each other
/// ("open door" is not the "closed door"); words of one sense agree ("shut", "closed").
const EXCLUSIVE_GROUPS: &[&[&[&str]]] = &[
    // Whether a door, gate or lid is open.
    &[&["closed", "shut", "locked"], &["open", "opened", "ajar", "unlocked"]],
    // Whether a seat is taken.
    &[&["occupied", "taken"], &["empty", "vacant", "unoccupied", "free"]],
    // A person's posture.
    &[&["seated", "sitting"], &["standing", "walking", "lying"]],
    // Whether a floor is wet.
    &[&["wet", "slippery", "damp"], &["dry"]],
    // What an object is made of.
    &[
        &["wooden", "wood"],
        &["glass"],
        &["metal", "metallic", "steel", "iron", "aluminium", "aluminum"],
        &["plastic"],
    ],
];

/// A label read as a noun phrase.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct NounPhrase {
    /// The words before the head, in order (normalised, singular).
    pub modifiers: Vec<String>,
    /// The head noun (normalised, singular).
    pub head: String,
}

impl NounPhrase {
    /// The phrase of `label`, or `None` when no word is left before the first
    /// preposition ("", "the", "on the floor").
    pub fn parse(label: &str) -> Option<NounPhrase> {
        let normal = normalize_label(label);
        let mut words: Vec<String> = Vec::new();
        for w in normal.split(|c: char| !c.is_alphanumeric()).filter(|w| !w.is_empty()) {
            if PHRASE_BREAKS.contains(&w) {
                break;
            }
            if !DETERMINERS.contains(&w) {
                words.push(singular(w));
            }
        }
        let head = words.pop()?;
        Some(NounPhrase { modifiers: words, head })
    }

    /// Whether `self` and `other` name the same kind of object: equal head nouns and no
    /// modifier of one contradicting a modifier of the other. A modifier only one of them
    /// has is fine ("wooden door" and "closed door" are both doors).
    pub fn same_object_as(&self, other: &NounPhrase) -> bool {
        self.head == other.head
            && !self.modifiers.iter().any(|a| other.modifiers.iter().any(|b| contradict(a, b)))
    }
}

/// Whether modifiers `a` and `b` belong to different senses of one exclusive group.
pub fn contradict(a: &str, b: &str) -> bool {
    EXCLUSIVE_GROUPS.iter().any(|group| {
        let sense = |w: &str| group.iter().position(|s| s.contains(&w));
        matches!((sense(a), sense(b)), (Some(x), Some(y)) if x != y)
    })
}

/// A word made singular: irregular plurals, "-ies" -> "-y", a final "s" (not "ss", "us").
pub fn singular(word: &str) -> String {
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

#[cfg(test)]
mod tests {
    use super::*;

    fn phrase(label: &str) -> (Vec<&'static str>, &'static str) {
        let p = NounPhrase::parse(label).unwrap();
        let leak = |s: String| &*Box::leak(s.into_boxed_str());
        (p.modifiers.into_iter().map(leak).collect(), leak(p.head))
    }

    #[test]
    fn the_head_is_the_last_noun_before_a_trailing_phrase() {
        assert_eq!(phrase("The Wooden Door"), (vec!["wooden"], "door"));
        assert_eq!(phrase("door frame"), (vec!["door"], "frame"));
        assert_eq!(phrase("door of the office"), (vec![], "door"));
        assert_eq!(phrase("chair with a seated person"), (vec![], "chair"));
        assert_eq!(phrase("half-open doors"), (vec!["half", "open"], "door"));
        assert_eq!(phrase("two people"), (vec!["two"], "person"));
        assert_eq!(NounPhrase::parse("on the floor"), None);
        assert_eq!(NounPhrase::parse("  the "), None);
    }

    #[test]
    fn contradicting_modifiers_are_senses_of_one_group() {
        assert!(contradict("open", "closed") && contradict("closed", "ajar"));
        assert!(contradict("glass", "wooden") && contradict("standing", "seated"));
        assert!(!contradict("shut", "closed") && !contradict("wooden", "closed"));
        assert!(!contradict("office", "rolling") && !contradict("open", "open"));
    }
}
