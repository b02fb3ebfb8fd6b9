//! Sign text: the public-domain 8x8 bitmap font (font8x8) and the layout of a text on a
//! rectangular face, word-wrapped and scaled to the largest size that fits.

use font8x8::legacy::BASIC_LEGACY;

/// Font cell size in font pixels.
pub const GLYPH: usize = 8;
/// Vertical distance between lines, in font pixels.
const LINE_PITCH: f64 = 10.0;
/// Share of the panel width and height the text may use.
const FILL: f64 = 0.88;

/// Whether `c` has a glyph (printable ASCII).
pub fn is_supported(c: char) -> bool {
    (' '..='~').contains(&c)
}

/// Rows of the glyph of `c`; bit `i` of a row is column `i` from the left.
pub fn glyph(c: char) -> [u8; 8] {
    if is_supported(c) { BASIC_LEGACY[c as usize] } else { BASIC_LEGACY['?' as usize] }
}

/// A text laid out on a panel of given width and height (metres).
#[derive(Debug, Clone, PartialEq)]
pub struct TextLayout {
    lines: Vec<Vec<char>>,
    /// Size of one font pixel on the panel (metres).
    module: f64,
    width: f64,
    height: f64,
}

impl TextLayout {
    /// Lays out `text` (explicit `\n` breaks, words wrapped) on a `width` x `height` panel,
    /// choosing the wrap that gives the largest letters.
    pub fn new(text: &str, width: f64, height: f64) -> TextLayout {
        let paragraphs: Vec<Vec<&str>> =
            text.split('\n').map(|p| p.split_whitespace().collect()).collect();
        let longest_word =
            paragraphs.iter().flatten().map(|w| w.chars().count()).max().unwrap_or(1).max(1);
        let total: usize = paragraphs.iter().map(|p| paragraph_len(p)).max().unwrap_or(1).max(1);
        let mut best: Option<TextLayout> = None;
        for limit in longest_word..=total {
            let lines = wrap(&paragraphs, limit);
            let layout = Self::with_lines(lines, width, height);
            if best.as_ref().is_none_or(|b| layout.module > b.module) {
                best = Some(layout);
            }
        }
        best.unwrap_or_else(|| Self::with_lines(vec![], width, height))
    }

    fn with_lines(lines: Vec<Vec<char>>, width: f64, height: f64) -> TextLayout {
        let cols = lines.iter().map(Vec::len).max().unwrap_or(0).max(1) as f64;
        let rows = lines.len().max(1) as f64;
        let text_h = LINE_PITCH * (rows - 1.0) + GLYPH as f64;
        let module = (FILL * width / (cols * GLYPH as f64)).min(FILL * height / text_h);
        TextLayout { lines, module, width, height }
    }

    pub fn lines(&self) -> &[Vec<char>] {
        &self.lines
    }

    /// Height of one font pixel on the panel (metres).
    pub fn module(&self) -> f64 {
        self.module
    }

    /// Whether the point `s` metres from the panel's left edge and `d` metres below its top
    /// edge is inked.
    pub fn ink(&self, s: f64, d: f64) -> bool {
        if self.lines.is_empty() || self.module <= 0.0 {
            return false;
        }
        let rows = self.lines.len() as f64;
        let block_h = (LINE_PITCH * (rows - 1.0) + GLYPH as f64) * self.module;
        let top = 0.5 * (self.height - block_h);
        let fy = (d - top) / self.module;
        if fy < 0.0 {
            return false;
        }
        let line = (fy / LINE_PITCH) as usize;
        let row_in_line = fy - line as f64 * LINE_PITCH;
        if line >= self.lines.len() || row_in_line >= GLYPH as f64 {
            return false;
        }
        let chars = &self.lines[line];
        let line_w = chars.len() as f64 * GLYPH as f64 * self.module;
        let fx = (s - 0.5 * (self.width - line_w)) / self.module;
        if fx < 0.0 {
            return false;
        }
        let col = fx as usize;
        let (ci, gx) = (col / GLYPH, col % GLYPH);
        let Some(&c) = chars.get(ci) else { return false };
        glyph(c)[row_in_line as usize] >> gx & 1 == 1
    }
}

fn paragraph_len(words: &[&str]) -> usize {
    words.iter().map(|w| w.chars().count()).sum::<usize>() + words.len().saturating_sub(1)
}

/// Greedy word wrap of each paragraph to lines of at most `limit` characters.
fn wrap(paragraphs: &[Vec<&str>], limit: usize) -> Vec<Vec<char>> {
    let mut out = Vec::new();
    for words in paragraphs {
        let mut line: Vec<char> = Vec::new();
        for w in words {
            let n = w.chars().count();
            let needed = if line.is_empty() { n } else { line.len() + 1 + n };
            if needed > limit && !line.is_empty() {
                out.push(std::mem::take(&mut line));
            }
            if !line.is_empty() {
                line.push(' ');
            }
            line.extend(w.chars());
        }
        out.push(line);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn text(layout: &TextLayout) -> Vec<String> {
        layout.lines().iter().map(|l| l.iter().collect()).collect()
    }

    #[test]
    fn wraps_to_the_largest_letters() {
        // Wide panel: one line is biggest.
        assert_eq!(text(&TextLayout::new("CAUTION WET FLOOR", 3.0, 0.3)), ["CAUTION WET FLOOR"]);
        // Tall narrow panel: one word per line.
        assert_eq!(
            text(&TextLayout::new("CAUTION WET FLOOR", 0.4, 1.0)),
            ["CAUTION", "WET", "FLOOR"]
        );
        // Explicit breaks are kept.
        assert_eq!(text(&TextLayout::new("WET\nFLOOR", 3.0, 0.3)), ["WET", "FLOOR"]);
    }

    #[test]
    fn module_fits_width_and_height() {
        let l = TextLayout::new("DANGER", 0.6, 0.4);
        assert!((l.module() - (0.88f64 * 0.6 / 48.0).min(0.88 * 0.4 / 8.0)).abs() < 1e-12);
        let l = TextLayout::new("A B C D", 0.1, 10.0);
        // Four lines of one letter: limited by width, 0.88 * 0.1 / 8.
        assert!((l.module() - 0.011).abs() < 1e-12);
    }

    #[test]
    fn ink_follows_the_glyph_bits() {
        let l = TextLayout::new("T", 0.8, 0.8);
        let m = l.module();
        let left = 0.5 * (0.8 - 8.0 * m);
        let top = 0.5 * (0.8 - 8.0 * m);
        let g = glyph('T');
        for (row, bits) in g.iter().enumerate() {
            for col in 0..8 {
                let s = left + (col as f64 + 0.5) * m;
                let d = top + (row as f64 + 0.5) * m;
                assert_eq!(l.ink(s, d), bits >> col & 1 == 1, "row {row} col {col}");
            }
        }
        assert!(!l.ink(0.01, 0.01) && !l.ink(0.79, 0.79), "margins are blank");
    }

    #[test]
    fn unsupported_characters_fall_back() {
        assert!(is_supported('A') && is_supported('~') && !is_supported('\u{e9}'));
        assert_eq!(glyph('\u{e9}'), glyph('?'));
    }
}
