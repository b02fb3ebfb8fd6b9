//! The label matcher's head-noun rule: a table of paraphrases that must match and of
//! different objects that must not, and properties against a model of noun phrases
//! built from known parts (head, modifiers with known contradictions, trailing phrase).

use lac_edge::perceive::matching::{TextMatch, text_match};
use lac_edge::perceive::noun_phrase::NounPhrase;
use proptest::prelude::*;

#[test]
fn paraphrases_match_and_different_objects_do_not() {
    use TextMatch::*;
    // (hazard label from the reasoner, instance label from the segmenter, expected)
    let table: &[(&str, &str, Option<TextMatch>)] = &[
        ("door", "door", Some(Exact)),
        ("The Doors", "door", Some(Exact)),
        ("door", "closed door", Some(Specialisation)),
        ("wooden door", "door", Some(Paraphrase)),
        ("open door", "door", Some(Paraphrase)),
        ("the door", "door", Some(Exact)),
        ("door of the office", "door", Some(Specialisation)),
        ("the door of the office", "closed door", Some(Specialisation)),
        ("wooden door", "closed door", Some(Paraphrase)),
        ("shut door", "closed door", Some(Paraphrase)),
        ("rolling chair", "chair", Some(Paraphrase)),
        ("office chair", "chair", Some(Paraphrase)),
        ("office chairs", "chair with a seated person", Some(Paraphrase)),
        ("chair", "chair with a seated person", Some(Specialisation)),
        ("seated person", "chair with a seated person", Some(Specialisation)),
        ("person on a chair", "chair with a seated person", Some(Specialisation)),
        ("wet floor sign", "sign", Some(Paraphrase)),
        ("chair with a seated person", "chair", Some(Part(0))),
        ("chair with a seated person", "person", Some(Part(1))),
        // Different head nouns: a part or a neighbour of the object, not the object.
        ("door", "door frame", None),
        ("closed door", "door frame", None),
        ("chair", "chair leg", None),
        ("chair", "chair back", None),
        ("danger sign", "danger sign header", None),
        ("door frame", "door", None),
        ("chair leg", "chair", None),
        ("wet floor", "wet floor sign", None),
        ("desk", "chair", None),
        // Contradicting modifiers.
        ("open door", "closed door", None),
        ("closed door", "open door", None),
        ("ajar door", "closed door", None),
        ("glass door", "wooden door", None),
        ("standing person", "chair with a seated person", None),
        ("empty chair", "occupied chair", None),
        ("chair with a seated person", "standing person", None),
        // Nothing left to match.
        ("the", "door", None),
        ("on the floor", "floor", None),
        ("", "door", None),
    ];
    let mut wrong = Vec::new();
    for &(hazard, instance, expected) in table {
        let got = text_match(hazard, instance);
        if got != expected {
            wrong.push(format!("{hazard:?} vs {instance:?}: got {got:?}, expected {expected:?}"));
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}

const HEADS: [&str; 5] = ["door", "chair", "sign", "frame", "leg"];
/// Modifiers that never contradict each other; nouns among them make noun compounds.
const FREE: [&str; 6] = ["office", "rolling", "old", "big", "door", "chair"];
/// (slot, values): values of one slot contradict each other.
const STATE: [&str; 2] = ["open", "closed"];
const MATERIAL: [&str; 2] = ["wooden", "glass"];

/// A noun phrase built from known parts.
#[derive(Debug, Clone)]
struct Built {
    article: bool,
    state: Option<usize>,
    material: Option<usize>,
    free: Vec<&'static str>,
    head: usize,
    plural: bool,
    trailing: Option<&'static str>,
}

impl Built {
    fn modifiers(&self) -> Vec<&'static str> {
        let mut m: Vec<&str> = self.state.map(|s| STATE[s]).into_iter().collect();
        m.extend(self.material.map(|s| MATERIAL[s]));
        m.extend(self.free.iter().copied());
        m
    }

    fn text(&self) -> String {
        let mut words: Vec<String> = Vec::new();
        if self.article {
            words.push("the".into());
        }
        words.extend(self.modifiers().iter().map(|s| s.to_string()));
        words.push(format!("{}{}", HEADS[self.head], if self.plural { "s" } else { "" }));
        if let Some(t) = self.trailing {
            words.push(t.into());
        }
        words.join(" ")
    }

    /// The expected match of `self` as the hazard against `instance`, from the parts.
    fn expected_against(&self, instance: &Built) -> Option<TextMatch> {
        let agree = |a: Option<usize>, b: Option<usize>| a.is_none() || b.is_none() || a == b;
        if self.head != instance.head
            || !agree(self.state, instance.state)
            || !agree(self.material, instance.material)
        {
            return None;
        }
        let content = |b: &Built| {
            let mut w = b.modifiers();
            w.push(HEADS[b.head]);
            w.extend(
                b.trailing
                    .iter()
                    .flat_map(|t| t.split(' '))
                    .filter(|w| !["the", "of", "a"].contains(w)),
            );
            w
        };
        if content(self) == content(instance) {
            return Some(TextMatch::Exact);
        }
        let theirs = instance.modifiers();
        if self.modifiers().iter().all(|m| theirs.contains(m)) {
            Some(TextMatch::Specialisation)
        } else {
            Some(TextMatch::Paraphrase)
        }
    }
}

fn built() -> impl Strategy<Value = Built> {
    (
        any::<bool>(),
        prop::option::of(0..2usize),
        prop::option::of(0..2usize),
        prop::sample::subsequence(FREE.to_vec(), 0..3),
        0..HEADS.len(),
        any::<bool>(),
        prop::option::of(prop::sample::select(vec![
            "of the office",
            "for a visitor",
            "at the desk",
        ])),
    )
        .prop_map(|(article, state, material, free, head, plural, trailing)| Built {
            article,
            state,
            material,
            free,
            head,
            plural,
            trailing,
        })
}

proptest! {
    #[test]
    fn the_parser_finds_the_head_and_modifiers_it_was_built_from(b in built()) {
        let p = NounPhrase::parse(&b.text()).expect("a built phrase has a head");
        prop_assert_eq!(p.head.as_str(), HEADS[b.head]);
        prop_assert_eq!(p.modifiers, b.modifiers().iter().map(|s| s.to_string()).collect::<Vec<_>>());
    }

    #[test]
    fn a_match_is_same_head_and_no_contradiction(h in built(), i in built()) {
        prop_assert_eq!(text_match(&h.text(), &i.text()), h.expected_against(&i));
    }

    #[test]
    fn case_spacing_and_articles_do_not_change_a_match(h in built(), i in built()) {
        let shouted = format!("  The  {} ", h.text().to_uppercase().replace(' ', "   "));
        prop_assert_eq!(text_match(&shouted, &i.text()), text_match(&h.text(), &i.text()));
    }

    #[test]
    fn a_noun_after_the_head_makes_a_different_object(b in built(), noun in prop::sample::select(vec!["frame", "leg", "header", "handle"])) {
        let mut plain = b.clone();
        plain.trailing = None;
        let compound = format!("{} {noun}", plain.text());
        prop_assume!(HEADS[b.head] != noun);
        prop_assert_eq!(text_match(&plain.text(), &compound), None);
        prop_assert_eq!(text_match(&compound, &plain.text()), None);
    }

    #[test]
    fn any_text_is_matched_without_panicking(h in "(?s).{0,60}", i in "(?s).{0,60}") {
        let _ = text_match(&h, &i);
        let _ = NounPhrase::parse(&h);
    }
}
