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
