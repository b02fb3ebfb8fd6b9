//! Finding hazard phrases in OCR text that merged or split words ("DANGERKEEP OUT",
//! "CAUTION WETFLOOR", "WET FL OOR") or confused look-alike characters ("CAUTI0N").
//!
//! The rule. Text and phrase are upper-cased and folded over OCR confusions (`0`->`O`,
//! `1` and `L`->`I`, `5`->`S`); the text is cut into tokens at every character that is not
//! a letter or digit, and the phrase's spaces are dropped. A phrase matches where its folded
//! letters run contiguously through consecutive tokens, so spaces may be missing or extra
//! anywhere. Each end of the run must sit at a token boundary, or inside a token only where
//! a merge with a neighbouring word is plausible: the phrase has at least
//! [`MIN_MERGED_PHRASE`] letters and the piece of the token cut off is a word of at least
//! [`MIN_MERGED_PIECE`] letters or begins (after the run) / ends (before it) with a word of
//! a configured phrase. So "DANGERKEEP" holds DANGER and KEEP OUT, "CAUTIONWET FLOOR" holds
//! CAUTION (the piece "WET" is a phrase word), while WET is not found in "BETWEEN" (too short
//! to match inside a word), nor CAUTION in "PRECAUTIONS" (pieces "PRE" and "S") or DANGER in
//! "DANGEROUS" (piece "OUS"). A prefix of four or more letters can still give a false match
//! ("FOREWARNING" holds WARNING).

/// Fewest folded letters of a phrase that may match inside a merged token.
pub const MIN_MERGED_PHRASE: usize = 5;
/// Fewest letters of a token piece cut off by a match for it to count as a merged word.
pub const MIN_MERGED_PIECE: usize = 4;

/// The character OCR confusions fold to (upper case in, upper case out).
pub fn fold(c: char) -> char {
    match c {
        '0' => 'O',
        '1' | 'L' => 'I',
        '5' => 'S',
        other => other,
    }
}

/// Upper-cased, folded letters of `text` with no separators.
fn folded(text: &str) -> Vec<char> {
    text.chars().filter(|c| c.is_alphanumeric()).flat_map(char::to_uppercase).map(fold).collect()
}

/// One configured phrase.
#[derive(Debug, Clone, PartialEq)]
struct Phrase {
    /// Upper case, words separated by one space.
    shown: String,
    letters: Vec<char>,
}

/// Where a phrase was found: its index in the configured list and the byte range of
/// `text` the run covers (from its first to its last letter).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PhraseMatch {
    pub phrase: usize,
    pub start: usize,
    pub end: usize,
}

/// One folded letter of the text with its place.
#[derive(Debug, Clone, Copy)]
struct Letter {
    folded: char,
    token: usize,
    start: usize,
    end: usize,
}

/// The configured hazard phrases and the words merges may border on.
#[derive(Debug, Clone, PartialEq)]
pub struct PhraseMatcher {
    phrases: Vec<Phrase>,
    vocabulary: Vec<Vec<char>>,
}

impl PhraseMatcher {
    /// A matcher for `phrases` (any case and spacing; phrases without letters are skipped).
    pub fn new<S: AsRef<str>>(phrases: &[S]) -> Self {
        let mut vocabulary: Vec<Vec<char>> = Vec::new();
        let phrases = phrases
            .iter()
            .filter_map(|p| {
                let shown = p
                    .as_ref()
                    .split(|c: char| !c.is_alphanumeric())
                    .filter(|w| !w.is_empty())
                    .collect::<Vec<_>>()
                    .join(" ")
                    .to_uppercase();
                for word in shown.split(' ').map(folded).filter(|w| !w.is_empty()) {
                    if !vocabulary.contains(&word) {
                        vocabulary.push(word);
                    }
                }
                let letters = folded(&shown);
                (!letters.is_empty()).then_some(Phrase { shown, letters })
            })
            .collect();
        PhraseMatcher { phrases, vocabulary }
    }

    /// The phrase of a match, upper case with single spaces.
    pub fn shown(&self, phrase: usize) -> &str {
        self.phrases.get(phrase).map(|p| p.shown.as_str()).unwrap_or("")
    }

    /// Whether any configured phrase is in `text`.
    pub fn any_in(&self, text: &str) -> bool {
        !self.find(text).is_empty()
    }

    /// Non-overlapping phrase matches in text order; where matches overlap the one that
    /// starts first, then the longer, is kept.
    pub fn find(&self, text: &str) -> Vec<PhraseMatch> {
        let letters = letters(text);
        let mut found: Vec<(usize, usize, usize)> = Vec::new();
        for (index, phrase) in self.phrases.iter().enumerate() {
            let n = phrase.letters.len();
            if n > letters.len() {
                continue;
            }
            for start in 0..=letters.len() - n {
                let run = &letters[start..start + n];
                if run.iter().zip(&phrase.letters).all(|(l, p)| l.folded == *p)
                    && self.plausible_ends(&letters, start, start + n)
                {
                    found.push((start, start + n, index));
                }
            }
        }
        found.sort_by(|a, b| a.0.cmp(&b.0).then(b.1.cmp(&a.1)).then(a.2.cmp(&b.2)));
        let mut kept: Vec<PhraseMatch> = Vec::new();
        let mut free_from = 0;
        for (start, end, phrase) in found {
            if start >= free_from {
                kept.push(PhraseMatch {
                    phrase,
                    start: letters[start].start,
                    end: letters[end - 1].end,
                });
                free_from = end;
            }
        }
        kept
    }

    /// `text` with every matched run written as its phrase, set apart from letters merged
    /// onto it by a space ("DANGERKEEP 0UT" -> "DANGER KEEP OUT"); the rest as read,
    /// whitespace collapsed.
    pub fn repaired(&self, text: &str) -> String {
        let mut out = String::with_capacity(text.len() + 8);
        let mut at = 0;
        for m in self.find(text) {
            out.push_str(&text[at..m.start]);
            if out.chars().next_back().is_some_and(char::is_alphanumeric) {
                out.push(' ');
            }
            out.push_str(self.shown(m.phrase));
            if text[m.end..].chars().next().is_some_and(char::is_alphanumeric) {
                out.push(' ');
            }
            at = m.end;
        }
        out.push_str(&text[at..]);
        out.split_whitespace().collect::<Vec<_>>().join(" ")
    }

    /// Whether a run `start..end` of `letters` may end where it does on both sides.
    fn plausible_ends(&self, letters: &[Letter], start: usize, end: usize) -> bool {
        let long_enough = end - start >= MIN_MERGED_PHRASE;
        let starts_clean = start == 0 || letters[start - 1].token != letters[start].token;
        let ends_clean = end == letters.len() || letters[end].token != letters[end - 1].token;
        let before = || {
            let token = letters[start].token;
            let first =
                letters[..start].iter().rposition(|l| l.token != token).map_or(0, |i| i + 1);
            letters[first..start].iter().map(|l| l.folded).collect::<Vec<_>>()
        };
        let after = || {
            let token = letters[end - 1].token;
            let stop = letters[end..]
                .iter()
                .position(|l| l.token != token)
                .map_or(letters.len(), |i| end + i);
            letters[end..stop].iter().map(|l| l.folded).collect::<Vec<_>>()
        };
        (starts_clean || long_enough && self.merged_piece(&before(), false))
            && (ends_clean || long_enough && self.merged_piece(&after(), true))
    }

    /// Whether a piece of a token cut off by a match reads as a word merged onto it:
    /// long enough, or bordering the match with a word of a configured phrase.
    fn merged_piece(&self, piece: &[char], after_the_match: bool) -> bool {
        piece.len() >= MIN_MERGED_PIECE
            || self.vocabulary.iter().any(|word| {
                if after_the_match { piece.starts_with(word) } else { piece.ends_with(word) }
            })
    }
}

/// Folded letters of `text`, each with its token number and byte range.
fn letters(text: &str) -> Vec<Letter> {
    let mut out = Vec::with_capacity(text.len());
    let mut token = 0;
    let mut in_token = false;
    for (start, c) in text.char_indices() {
        if !c.is_alphanumeric() {
            if in_token {
                token += 1;
                in_token = false;
            }
            continue;
        }
        in_token = true;
        let end = start + c.len_utf8();
        for upper in c.to_uppercase() {
            out.push(Letter { folded: fold(upper), token, start, end });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    const DEFAULTS: &[&str] = super::super::signs::DEFAULT_HAZARD_PHRASES;

    fn found(text: &str) -> Vec<&'static str> {
        let m = PhraseMatcher::new(DEFAULTS);
        m.find(text).iter().map(|f| DEFAULTS[f.phrase]).collect()
    }

    #[test]
    fn whole_words_in_any_case_and_punctuation() {
        assert_eq!(found("Caution: wet-floor!"), ["CAUTION", "WET FLOOR"]);
        assert_eq!(found("DANGER KEEP OUT"), ["DANGER", "KEEP OUT"]);
        assert!(found("MEETING ROOM").is_empty());
        assert!(found("FLOOR WET").is_empty());
        assert!(found("").is_empty());
        assert!(PhraseMatcher::new(&["", "--"]).find("anything").is_empty());
    }

    #[test]
    fn merged_words_are_found() {
        assert_eq!(found("DANGERKEEP OUT"), ["DANGER", "KEEP OUT"]);
        assert_eq!(found("CAUTION WETFLOOR"), ["CAUTION", "WET FLOOR"]);
        assert_eq!(found("CAUTIONWETFLOOR"), ["CAUTION", "WET FLOOR"]);
        assert_eq!(found("CAUTIONWET FLOOR"), ["CAUTION", "WET FLOOR"]);
        assert_eq!(found("DONOTENTER"), ["DO NOT ENTER"]);
        assert_eq!(found("DANGERNO ENTRY"), ["DANGER", "NO ENTRY"]);
    }

    #[test]
    fn split_words_are_found() {
        assert_eq!(found("WET FL OOR"), ["WET FLOOR"]);
        assert_eq!(found("D ANGER"), ["DANGER"]);
        assert_eq!(found("KEE POUT"), ["KEEP OUT"]);
    }

    #[test]
    fn look_alike_characters_are_found() {
        assert_eq!(found("CAUTI0N WET FL00R"), ["CAUTION", "WET FLOOR"]);
        assert_eq!(found("SL1PPERY"), ["SLIPPERY"]);
        assert_eq!(found("WARN1NG"), ["WARNING"]);
        assert_eq!(found("FIOOR WET"), Vec::<&str>::new());
        assert_eq!(found("WET FIOOR"), ["WET FLOOR"]);
        assert_eq!(found("KEEP 0UT"), ["KEEP OUT"]);
        assert_eq!(found("5LIPPERY"), ["SLIPPERY"]);
    }

    #[test]
    fn phrases_inside_unrelated_words_are_not_found() {
        let m = PhraseMatcher::new(&["WET", "EXIT", "CAUTION", "DANGER", "WARNING"]);
        for text in ["BETWEEN", "EXITING", "PRECAUTIONS", "DANGEROUS", "ENDANGERED", "SWEET"] {
            assert!(m.find(text).is_empty(), "{text}: {:?}", m.find(text));
        }
        // Short phrases still match as whole words, with confusions.
        assert!(m.any_in("WET PAINT") && m.any_in("EX1T"));
        // A long prefix is read as a merged word: the documented false match.
        assert!(m.any_in("FOREWARNING"));
    }

    #[test]
    fn repaired_text_spells_the_phrases() {
        let m = PhraseMatcher::new(DEFAULTS);
        assert_eq!(m.repaired("DANGERKEEP OUT"), "DANGER KEEP OUT");
        assert_eq!(m.repaired("CAUTI0N WETFL00R"), "CAUTION WET FLOOR");
        assert_eq!(m.repaired("Danger: high voltage"), "DANGER: high voltage");
        assert_eq!(m.repaired("MEETING  ROOM"), "MEETING ROOM");
    }

    #[test]
    fn byte_ranges_cover_the_run() {
        let m = PhraseMatcher::new(&["WET FLOOR"]);
        let text = "é wet-fl00r!";
        let hit = m.find(text)[0];
        assert_eq!(&text[hit.start..hit.end], "wet-fl00r");
    }

    proptest! {
        /// Removing or inserting spaces anywhere in a phrase keeps it found.
        #[test]
        fn respaced_phrases_are_found(
            phrase in prop::sample::select(DEFAULTS.to_vec()),
            cuts in prop::collection::vec(any::<bool>(), 0..16),
            around in prop::sample::select(vec![("", ""), ("NOTICE ", " AHEAD"), ("", "!"), ("- ", " -")]),
        ) {
            let letters: Vec<char> = phrase.chars().filter(|c| *c != ' ').collect();
            let mut respaced = String::new();
            for (i, c) in letters.iter().enumerate() {
                if i > 0 && cuts.get(i).copied().unwrap_or(false) {
                    respaced.push(' ');
                }
                respaced.push(*c);
            }
            let text = format!("{}{respaced}{}", around.0, around.1);
            let m = PhraseMatcher::new(&[phrase]);
            prop_assert!(m.any_in(&text), "{text:?}");
        }

        #[test]
        fn never_panics(text in "(?s).{0,80}") {
            let m = PhraseMatcher::new(DEFAULTS);
            let _ = m.repaired(&text);
        }
    }
}
