//! `lac-bench perceive`'s sign read rate: hazard signs rendered by render_sign.py with one
//! variation at a time (font, size, colours, rotation, blur, JPEG quality) are read by the
//! real PP-OCR models; reports per variation how many the sign reader turns into the
//! expected hazard, against the whole-word phrase rule on the same OCR text, and how many
//! non-hazard signs became hazards.

use std::path::Path;

use anyhow::Context;
use lac_edge::perceive::Segmenter;
use lac_edge::perceive::onnx::RuntimeConfig;
use lac_edge::perceive::raster::still_frame;
use lac_edge::perceive::text_signs::{SignReader, SignReaderConfig};
use lac_shared::normalize_label;
use serde_json::{Value, json};

/// Hazard signs (lines split by `|`) and the label the reader must give each.
const HAZARD_SIGNS: &[(&str, &str)] = &[
    ("DANGER KEEP OUT", "danger keep out sign"),
    ("CAUTION|WET FLOOR", "caution wet floor sign"),
    ("WARNING|SLIPPERY", "warning slippery sign"),
    ("DO NOT ENTER", "do not enter sign"),
    ("NO ENTRY", "no entry sign"),
];
/// Signs that must not become hazards.
const OTHER_SIGNS: &[&str] = &["MEETING ROOM", "EXIT", "PRECAUTIONS", "ROOM 101"];

const DEJAVU: &str = "/usr/share/fonts/truetype/dejavu";

/// (axis, value shown, render options); each varies one axis of the base sign (Pillow's
/// font, 36 px, black on yellow, upright, sharp, PNG).
fn variations() -> Vec<(&'static str, String, Value)> {
    let mut out = vec![("base", "plain".to_string(), json!({}))];
    for face in [
        "DejaVuSans",
        "DejaVuSans-Bold",
        "DejaVuSerif",
        "DejaVuSansMono",
        "DejaVuSansCondensed-Bold",
    ] {
        let path = Path::new(DEJAVU).join(format!("{face}.ttf"));
        if path.is_file() {
            out.push(("font", face.to_string(), json!({"font": path.display().to_string()})));
        }
    }
    for size in [18, 24, 28, 56] {
        out.push(("size", format!("{size} px"), json!({"size": size})));
    }
    for (name, ink, board) in [
        ("white on red", "255,255,255", "200,20,20"),
        ("white on blue", "255,255,255", "20,60,170"),
        ("black on white", "0,0,0", "245,245,245"),
        ("red on white", "200,0,0", "245,245,245"),
    ] {
        out.push(("colours", name.to_string(), json!({"ink": ink, "board": board})));
    }
    for degrees in [-10.0, -5.0, 5.0, 10.0] {
        out.push(("rotation", format!("{degrees} deg"), json!({"rotate": degrees})));
    }
    for radius in [1.0, 1.5, 2.0, 3.0] {
        out.push(("blur", format!("radius {radius}"), json!({"blur": radius})));
    }
    for quality in [60, 30] {
        out.push(("jpeg", format!("quality {quality}"), json!({"jpeg": quality})));
    }
    out.push((
        "combined",
        "rotated 10, blur 1, jpeg 60".to_string(),
        json!({"rotate": 10.0, "blur": 1.0, "jpeg": 60}),
    ));
    out
}

/// The phrase rule before merged words were handled: the phrase's words appear
/// consecutively among the text's words, and the label is the text as read.
fn whole_word_label(text: &str, phrases: &[String]) -> Option<String> {
    let words = |t: &str| -> Vec<String> {
        t.split(|c: char| !c.is_alphanumeric())
            .filter(|w| !w.is_empty())
            .map(str::to_uppercase)
            .collect()
    };
    let text_words = words(text);
    phrases
        .iter()
        .map(|p| words(p))
        .any(|p| !p.is_empty() && text_words.windows(p.len()).any(|w| w == p.as_slice()))
        .then(|| normalize_label(&format!("{text} sign")))
}

#[derive(Default, Clone, Copy)]
struct Tally {
    signs: usize,
    read: usize,
    whole_word_read: usize,
    exact_text: usize,
    others: usize,
    false_hazards: usize,
    whole_word_false_hazards: usize,
}

impl Tally {
    fn add(&mut self, o: &Tally) {
        self.signs += o.signs;
        self.read += o.read;
        self.whole_word_read += o.whole_word_read;
        self.exact_text += o.exact_text;
        self.others += o.others;
        self.false_hazards += o.false_hazards;
        self.whole_word_false_hazards += o.whole_word_false_hazards;
    }

    fn json(&self) -> Value {
        let rate =
            |n: usize, d: usize| if d == 0 { Value::Null } else { json!(n as f64 / d as f64) };
        json!({
            "hazard_signs": self.signs,
            "read_rate": rate(self.read, self.signs),
            "whole_word_read_rate": rate(self.whole_word_read, self.signs),
            "exact_text_rate": rate(self.exact_text, self.signs),
            "other_signs": self.others,
            "false_hazards": self.false_hazards,
            "whole_word_false_hazards": self.whole_word_false_hazards,
        })
    }
}

/// Renders the set, reads it and prints the read rates (one JSON line with `json_out`).
pub fn report(python: &Path, work: &Path, ppocr: &Path, json_out: bool) -> anyhow::Result<()> {
    let dir = work.join("read-rate");
    std::fs::create_dir_all(&dir)?;
    let variations = variations();
    let mut specs = Vec::new();
    // (variation index, Some(expected label) for hazard signs, rendered lines)
    let mut cases: Vec<(usize, Option<&str>, &str)> = Vec::new();
    for (v, (axis, _, options)) in variations.iter().enumerate() {
        let others: &[&str] = if matches!(*axis, "base" | "font") { OTHER_SIGNS } else { &[] };
        let signs = HAZARD_SIGNS
            .iter()
            .map(|(l, e)| (*l, Some(*e)))
            .chain(others.iter().map(|l| (*l, None)));
        for (lines, expected) in signs {
            let mut spec = json!({"lines": lines, "at": "40,180", "size": 36});
            for (k, value) in options.as_object().context("options")? {
                spec[k] = value.clone();
            }
            let ext = if spec.get("jpeg").is_some() { "jpg" } else { "png" };
            spec["out"] =
                dir.join(format!("sign-{}.{ext}", specs.len())).display().to_string().into();
            specs.push(spec);
            cases.push((v, expected, lines));
        }
    }
    let list = dir.join("specs.json");
    std::fs::write(&list, serde_json::to_vec(&specs)?)?;
    super::script(python, "render_sign.py", &["--batch", list.to_str().context("path")?])?;

    let config = SignReaderConfig {
        models: ppocr.to_path_buf(),
        runtime: RuntimeConfig { intra_op_threads: 0, ..RuntimeConfig::default() },
        ..SignReaderConfig::default()
    };
    let phrases = config.hazard_phrases.clone();
    let mut reader = SignReader::new(config)?;
    let mut tallies = vec![Tally::default(); variations.len()];
    let mut misses = Vec::new();
    for ((v, expected, lines), spec) in cases.iter().zip(&specs) {
        let path = spec["out"].as_str().context("path")?;
        let frame = still_frame(image::open(path)?.to_rgb8(), "bench");
        let out = reader.segment(&frame, &[])?;
        let texts: Vec<String> = reader.last_signs().iter().map(|s| s.text.clone()).collect();
        let whole_word: Vec<String> =
            texts.iter().filter_map(|t| whole_word_label(t, &phrases)).collect();
        let t = &mut tallies[*v];
        match expected {
            Some(label) => {
                t.signs += 1;
                let read = out.masks.iter().any(|m| m.label == *label);
                t.read += usize::from(read);
                t.whole_word_read += usize::from(whole_word.iter().any(|l| l == label));
                t.exact_text += usize::from(texts.iter().any(|s| *s == lines.replace('|', " ")));
                if !read {
                    misses.push(format!("{}: {lines:?} read as {texts:?}", variations[*v].1));
                }
            }
            None => {
                t.others += 1;
                t.false_hazards += usize::from(!out.masks.is_empty());
                t.whole_word_false_hazards += usize::from(!whole_word.is_empty());
            }
        }
    }

    let mut overall = Tally::default();
    let mut rows = Vec::new();
    for ((axis, value, _), t) in variations.iter().zip(&tallies) {
        overall.add(t);
        let mut row = t.json();
        row["axis"] = json!(axis);
        row["variation"] = json!(value);
        rows.push(row);
    }
    if json_out {
        let mut all = overall.json();
        all["case"] = json!("text-signs read rate");
        all["by_variation"] = json!(rows);
        all["misses"] = json!(misses);
        println!("{}", serde_json::to_string(&all)?);
        return Ok(());
    }
    let pct = |v: &Value| v.as_f64().map_or("-".to_string(), |r| format!("{:.0}%", 100.0 * r));
    println!("text-signs read rate (rendered signs, real PP-OCR models):");
    println!(
        "  {:<40} {:>5} {:>6} {:>11} {:>11}",
        "variation", "signs", "read", "whole-word", "exact text"
    );
    for row in &rows {
        println!(
            "  {:<40} {:>5} {:>6} {:>11} {:>11}",
            format!(
                "{}: {}",
                row["axis"].as_str().unwrap_or(""),
                row["variation"].as_str().unwrap_or("")
            ),
            row["hazard_signs"].as_u64().unwrap_or(0),
            pct(&row["read_rate"]),
            pct(&row["whole_word_read_rate"]),
            pct(&row["exact_text_rate"]),
        );
    }
    let all = overall.json();
    println!(
        "  {:<40} {:>5} {:>6} {:>11} {:>11}",
        "all",
        all["hazard_signs"].as_u64().unwrap_or(0),
        pct(&all["read_rate"]),
        pct(&all["whole_word_read_rate"]),
        pct(&all["exact_text_rate"]),
    );
    println!(
        "  non-hazard signs: {} hazards from {} signs (whole-word rule: {})",
        overall.false_hazards, overall.others, overall.whole_word_false_hazards
    );
    for miss in &misses {
        println!("  missed {miss}");
    }
    Ok(())
}
