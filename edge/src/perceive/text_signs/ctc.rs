//! Greedy CTC decoding of a recognition model's per-step class probabilities: best
//! class per step, repeats collapsed, blanks (class 0) dropped; confidence is the mean
//! probability of the kept steps.

/// Decodes `steps x classes` probabilities with `charset[class]` (class 0 = blank).
/// Returns the text and its confidence (0 for empty text).
pub fn greedy_decode(probs: &[f32], classes: usize, charset: &[String]) -> (String, f32) {
    let mut text = String::new();
    let mut confidences = Vec::new();
    let mut previous = usize::MAX;
    if classes == 0 {
        return (text, 0.0);
    }
    for step in probs.chunks_exact(classes) {
        let (best, p) = step
            .iter()
            .enumerate()
            .fold((0usize, f32::NEG_INFINITY), |acc, (i, &p)| if p > acc.1 { (i, p) } else { acc });
        if best != previous
            && best != 0
            && let Some(c) = charset.get(best)
        {
            text.push_str(c);
            confidences.push(p);
        }
        previous = best;
    }
    let confidence = if confidences.is_empty() {
        0.0
    } else {
        confidences.iter().sum::<f32>() / confidences.len() as f32
    };
    (text, confidence)
}

/// The class list of a PP-OCR recogniser: blank, the model's characters (one per line
/// of its `character` metadata), then a space.
pub fn charset_from_metadata(characters: &str) -> Vec<String> {
    let mut set = vec!["blank".to_string()];
    set.extend(characters.lines().map(str::to_string));
    set.push(" ".to_string());
    set
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn one_hot(seq: &[usize], classes: usize) -> Vec<f32> {
        seq.iter()
            .flat_map(|&c| {
                (0..classes).map(move |i| if i == c { 0.9 } else { 0.1 / classes as f32 })
            })
            .collect()
    }

    #[test]
    fn repeats_collapse_and_blanks_separate() {
        let charset = charset_from_metadata("A\nB\nO");
        // A A _ A B B _ _ O -> "AABO"
        let probs = one_hot(&[1, 1, 0, 1, 2, 2, 0, 0, 3], 5);
        let (text, conf) = greedy_decode(&probs, 5, &charset);
        assert_eq!(text, "AABO");
        assert!((conf - 0.9).abs() < 1e-6);
        assert_eq!(charset.last().unwrap(), " ");
    }

    proptest! {
        /// Against an independent encoder: any text encoded with blanks between repeats
        /// and random repetitions decodes back to itself.
        #[test]
        fn decode_inverts_ctc_encoding(text in prop::collection::vec(1usize..6, 0..20), reps in prop::collection::vec(1usize..4, 20)) {
            let charset = charset_from_metadata("a\nb\nc\nd");
            let mut seq = Vec::new();
            for (i, &c) in text.iter().enumerate() {
                if i > 0 && text[i - 1] == c { seq.push(0); }
                for _ in 0..reps[i] { seq.push(c); }
            }
            let (decoded, _) = greedy_decode(&one_hot(&seq, 6), 6, &charset);
            let expected: String = text.iter().map(|&c| charset[c].clone()).collect();
            prop_assert_eq!(decoded, expected);
        }

        #[test]
        fn decoding_arbitrary_probabilities_never_panics(probs in prop::collection::vec(-1.0f32..1.0, 0..100), classes in 0usize..12) {
            let charset = charset_from_metadata("x\ny");
            let _ = greedy_decode(&probs, classes, &charset);
        }
    }
}
