//! The `text-signs` backend: reads text in the frame with PP-OCR, groups lines that
//! sit together into signs, and turns a sign whose text holds a hazard phrase (WET
//! FLOOR, DANGER, ...; found even where OCR merged words or confused look-alike
//! characters, see [`super::phrases`]) or names a current hazard label into a mask over
//! the sign.

use std::path::PathBuf;
use std::time::Instant;

use lac_shared::{RgbdFrame, normalize_label};
use serde::{Deserialize, Serialize};

use super::det::{DetectorConfig, TextDetector};
use super::geometry::{Point, convex_hull, fill_convex};
use super::phrases::PhraseMatcher;
use super::rec::{TextLine, TextRecognizer};
use crate::map::Anxiety;
use crate::perceive::matching::content_words;
use crate::perceive::onnx::runtime::RuntimeConfig;
use crate::perceive::raster::RgbImage;
use crate::perceive::{HazardMask, HazardQuery, PerceiveError, Segmentation, Segmenter};

const BACKEND: &str = "text-signs";

/// Words that name the sign itself rather than what it says.
const SIGN_WORDS: &[&str] = &["sign", "board", "notice", "poster", "label", "placard", "signage"];

/// Configuration of the sign reader.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SignReaderConfig {
    /// Directory with the two PP-OCR models.
    pub models: PathBuf,
    pub det_model: PathBuf,
    pub rec_model: PathBuf,
    pub runtime: RuntimeConfig,
    pub detector: DetectorConfig,
    /// Lines read with a lower mean character probability are ignored.
    pub min_text_confidence: f32,
    /// Phrases that make a sign a hazard (any case; matched through merged or split
    /// words and look-alike characters by the rule of [`super::phrases`]).
    pub hazard_phrases: Vec<String>,
    /// Anxiety of a sign found by its phrase (a matched hazard label keeps its own).
    pub anxiety: u8,
    /// The mask reaches this many line heights beyond the text.
    pub margin_lines: f64,
}

/// The phrases that make a sign a hazard by default.
pub const DEFAULT_HAZARD_PHRASES: &[&str] = &[
    "WET FLOOR",
    "CAUTION",
    "DANGER",
    "WARNING",
    "NO ENTRY",
    "KEEP OUT",
    "DO NOT ENTER",
    "SLIPPERY",
];

impl Default for SignReaderConfig {
    fn default() -> Self {
        SignReaderConfig {
            models: PathBuf::from("models/ppocr"),
            det_model: PathBuf::from("ch_PP-OCRv4_det_infer.onnx"),
            rec_model: PathBuf::from("ch_PP-OCRv4_rec_infer.onnx"),
            runtime: RuntimeConfig::default(),
            detector: DetectorConfig::default(),
            min_text_confidence: 0.5,
            hazard_phrases: DEFAULT_HAZARD_PHRASES.iter().map(|p| p.to_string()).collect(),
            anxiety: 2,
            margin_lines: 0.3,
        }
    }
}

/// Text read on one sign: its lines top to bottom and the region they cover.
#[derive(Debug, Clone, PartialEq)]
pub struct SignText {
    /// Lines joined by spaces.
    pub text: String,
    pub lines: Vec<TextLine>,
    /// Mean line confidence times mean detection score.
    pub confidence: f32,
    /// Convex outline of the sign region (text grown by the margin), frame pixels.
    pub outline: Vec<Point>,
}

/// Whether the sign text names `label`: every content word of the label that does not
/// name the sign itself appears in the text ("wet floor sign" in "CAUTION WET FLOOR").
pub fn names_label(text: &str, label: &str) -> bool {
    let text_words: Vec<String> = content_words(text);
    let wanted: Vec<String> =
        content_words(label).into_iter().filter(|w| !SIGN_WORDS.contains(&w.as_str())).collect();
    !wanted.is_empty() && wanted.iter().all(|w| text_words.contains(w))
}

fn bbox(line: &TextLine) -> [f64; 4] {
    let xs = line.corners.iter().map(|p| p[0]);
    let ys = line.corners.iter().map(|p| p[1]);
    [
        xs.clone().fold(f64::MAX, f64::min),
        ys.clone().fold(f64::MAX, f64::min),
        xs.fold(f64::MIN, f64::max),
        ys.fold(f64::MIN, f64::max),
    ]
}

/// Groups lines into signs: two lines belong together when the vertical gap between
/// them is under one and a half line heights, they overlap horizontally, and their heights differ
/// by less than a factor of two.
pub fn group_lines(lines: &[TextLine]) -> Vec<Vec<usize>> {
    let boxes: Vec<[f64; 4]> = lines.iter().map(bbox).collect();
    let mut parent: Vec<usize> = (0..lines.len()).collect();
    fn find(p: &mut [usize], i: usize) -> usize {
        let mut r = i;
        while p[r] != r {
            r = p[r];
        }
        p[i] = r;
        r
    }
    for i in 0..lines.len() {
        for j in i + 1..lines.len() {
            let (a, b) = (boxes[i], boxes[j]);
            let (ha, hb) = (a[3] - a[1], b[3] - b[1]);
            let gap = (a[1].max(b[1]) - a[3].min(b[3])).max(0.0);
            let overlap = a[2].min(b[2]) - a[0].max(b[0]);
            if gap < 1.5 * ha.min(hb) && overlap > 0.0 && ha.max(hb) < 2.0 * ha.min(hb) {
                let (ri, rj) = (find(&mut parent, i), find(&mut parent, j));
                parent[ri] = rj;
            }
        }
    }
    let mut groups: Vec<Vec<usize>> = Vec::new();
    let mut root_of: Vec<(usize, usize)> = Vec::new();
    for i in 0..lines.len() {
        let r = find(&mut parent, i);
        match root_of.iter().find(|(root, _)| *root == r) {
            Some(&(_, g)) => groups[g].push(i),
            None => {
                root_of.push((r, groups.len()));
                groups.push(vec![i]);
            }
        }
    }
    for g in &mut groups {
        g.sort_by(|&a, &b| {
            boxes[a][1].total_cmp(&boxes[b][1]).then(boxes[a][0].total_cmp(&boxes[b][0]))
        });
    }
    groups
}

/// Signs from lines: grouped, text joined, outline grown by `margin_lines`.
pub fn signs_from_lines(lines: &[TextLine], margin_lines: f64) -> Vec<SignText> {
    group_lines(lines)
        .into_iter()
        .map(|g| {
            let members: Vec<TextLine> = g.iter().map(|&i| lines[i].clone()).collect();
            let text = members.iter().map(|l| l.text.trim()).collect::<Vec<_>>().join(" ");
            let n = members.len() as f32;
            let rec = members.iter().map(|l| l.confidence).sum::<f32>() / n;
            let det = members.iter().map(|l| l.det_score).sum::<f32>() / n;
            let mut pts = Vec::new();
            for l in &members {
                let b = bbox(l);
                let m = (b[3] - b[1]) * margin_lines;
                let c = [(b[0] + b[2]) / 2.0, (b[1] + b[3]) / 2.0];
                for p in &l.corners {
                    let (dx, dy) = (p[0] - c[0], p[1] - c[1]);
                    pts.push([p[0] + m * dx.signum(), p[1] + m * dy.signum()]);
                }
            }
            SignText { text, lines: members, confidence: rec * det, outline: convex_hull(&pts) }
        })
        .collect()
}

/// Milliseconds per stage, in order.
pub type StageTimes = Vec<(String, f64)>;

/// PP-OCR detection + recognition, sessions created once.
pub struct SignReader {
    detector: TextDetector,
    recognizer: TextRecognizer,
    config: SignReaderConfig,
    phrases: PhraseMatcher,
    last_signs: Vec<SignText>,
}

fn backend_error(e: impl std::fmt::Display) -> PerceiveError {
    PerceiveError::Backend { backend: BACKEND, reason: e.to_string() }
}

impl SignReader {
    /// Loads both models; fails naming the file when one is missing or does not fit.
    pub fn new(config: SignReaderConfig) -> Result<Self, PerceiveError> {
        if !(1..=3).contains(&config.anxiety) {
            return Err(backend_error(format!("anxiety {} not in 1..=3", config.anxiety)));
        }
        if config.detector.limit_side_len < 32 || config.detector.limit_side_len > 4096 {
            return Err(backend_error(format!(
                "detector.limit_side_len {} not in 32..=4096",
                config.detector.limit_side_len
            )));
        }
        let detector = TextDetector::load(
            &config.models.join(&config.det_model),
            config.detector.clone(),
            &config.runtime,
        )
        .map_err(backend_error)?;
        let recognizer =
            TextRecognizer::load(&config.models.join(&config.rec_model), &config.runtime)
                .map_err(backend_error)?;
        let phrases = PhraseMatcher::new(&config.hazard_phrases);
        Ok(SignReader { detector, recognizer, config, phrases, last_signs: Vec::new() })
    }

    /// Every sign read in `image`, hazardous or not, with the time per stage.
    pub fn read(&mut self, image: &RgbImage) -> Result<(Vec<SignText>, StageTimes), PerceiveError> {
        let t = Instant::now();
        let boxes = self.detector.detect(image).map_err(backend_error)?;
        let det_ms = t.elapsed().as_secs_f64() * 1e3;
        let t = Instant::now();
        let lines = self
            .recognizer
            .read(image, &boxes, self.config.min_text_confidence)
            .map_err(backend_error)?;
        let rec_ms = t.elapsed().as_secs_f64() * 1e3;
        let signs = signs_from_lines(&lines, self.config.margin_lines);
        Ok((signs, vec![("detect".into(), det_ms), ("recognise".into(), rec_ms)]))
    }

    /// The signs read in the last segmented frame (context for the reasoner).
    pub fn last_signs(&self) -> &[SignText] {
        &self.last_signs
    }

    /// The hazard a sign stands for: a current label its text names (with that label's
    /// anxiety, or the configured one when unscored), else a hazard phrase it holds,
    /// labelled by the text with its phrases spelled out ("DANGERKEEP 0UT" ->
    /// "danger keep out sign"). Labels are looked for in that repaired text too.
    pub fn hazard_of(&self, sign: &SignText, hazards: &[HazardQuery]) -> Option<(String, Anxiety)> {
        let repaired = self.phrases.repaired(&sign.text);
        if let Some(h) = hazards.iter().find(|h| names_label(&repaired, &h.label)) {
            let anxiety = match h.anxiety {
                Anxiety::Unscored => Anxiety::Level(self.config.anxiety),
                a => a,
            };
            return Some((h.label.clone(), anxiety));
        }
        self.phrases.any_in(&sign.text).then(|| {
            (normalize_label(&format!("{repaired} sign")), Anxiety::Level(self.config.anxiety))
        })
    }
}

impl Segmenter for SignReader {
    fn name(&self) -> &'static str {
        BACKEND
    }

    fn segment(
        &mut self,
        frame: &RgbdFrame,
        hazards: &[HazardQuery],
    ) -> Result<Segmentation, PerceiveError> {
        let total = Instant::now();
        let image = RgbImage::from_color(&frame.color, BACKEND)?;
        let (w, h) = (image.width, image.height);
        let (signs, timings) = self.read(&image)?;
        let mut out = Segmentation { width: w, height: h, ..Default::default() };
        for sign in &signs {
            let Some((label, anxiety)) = self.hazard_of(sign, hazards) else { continue };
            let mut mask = vec![0u8; w * h];
            fill_convex(&sign.outline, w, h, |x, y| mask[y * w + x] = 1);
            out.masks.push(HazardMask {
                label,
                anxiety,
                confidence: sign.confidence,
                mask,
                text: Some(sign.text.clone()),
            });
        }
        out.timings_ms = timings.into_iter().collect();
        out.timings_ms.insert("total".into(), total.elapsed().as_secs_f64() * 1e3);
        self.last_signs = signs;
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(text: &str, x0: f64, y0: f64, x1: f64, y1: f64) -> TextLine {
        TextLine {
            text: text.into(),
            confidence: 0.9,
            corners: [[x0, y0], [x1, y0], [x1, y1], [x0, y1]],
            det_score: 0.8,
        }
    }

    #[test]
    fn labels_are_named_without_the_sign_words() {
        assert!(names_label("CAUTION WET FLOOR", "wet floor sign"));
        assert!(names_label("DANGER HIGH VOLTAGE", "high voltage"));
        assert!(!names_label("CAUTION WET FLOOR", "closed door"));
        assert!(!names_label("CAUTION", "sign"));
    }

    #[test]
    fn stacked_lines_form_one_sign_and_distant_ones_do_not() {
        let lines = vec![
            line("WET FLOOR", 200.0, 240.0, 440.0, 275.0),
            line("CAUTION", 205.0, 170.0, 395.0, 205.0),
            line("EXIT", 20.0, 20.0, 80.0, 40.0),
        ];
        let signs = signs_from_lines(&lines, 0.3);
        assert_eq!(signs.len(), 2);
        assert_eq!(signs[0].text, "CAUTION WET FLOOR");
        assert_eq!(signs[1].text, "EXIT");
        assert!((signs[0].confidence - 0.72).abs() < 1e-6);
        // The outline covers both lines and the gap between them, grown by 0.3 lines.
        let o = &signs[0].outline;
        assert!(super::super::geometry::inside_convex(o, [300.0, 222.0]));
        assert!(super::super::geometry::inside_convex(o, [196.0, 168.0]));
        assert!(!super::super::geometry::inside_convex(o, [300.0, 300.0]));
    }
}
