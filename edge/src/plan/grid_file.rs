//! Reading a saved cost grid from a NumPy `.npy` file (2-D float32 or float64, row index =
//! y, values in [0, 1], NaN for unknown), with sizes bounded before anything is allocated.

use ndarray::Array2;
use ndarray_npy::ReadNpyExt;
use ndarray_npy::npy::header::Header;
use thiserror::Error;

/// Largest grid accepted from a file (8192 x 8192 cells).
pub const MAX_FILE_CELLS: usize = 1 << 26;
/// Largest `.npy` header accepted (NumPy's own default limit is 10 000 bytes).
const MAX_HEADER_BYTES: usize = 10_000;
/// Deepest bracket nesting accepted in the header (a real one has 2).
const MAX_HEADER_NESTING: usize = 8;

/// A cost grid read from a file: `costs[y * width + x]`.
#[derive(Debug, Clone, PartialEq)]
pub struct CostGridFile {
    pub width: usize,
    pub height: usize,
    pub costs: Vec<f32>,
}

#[derive(Debug, Clone, PartialEq, Error)]
pub enum GridFileError {
    #[error("not a .npy file: {0}")]
    Format(String),
    #[error("expected a 2-D array, found shape {0:?}")]
    Dimensions(Vec<usize>),
    #[error("unsupported dtype {0}; expected float32 or float64")]
    DType(String),
    #[error("grid of shape {0:?} is empty")]
    Empty(Vec<usize>),
    #[error("grid of shape {shape:?} exceeds the limit of {max} cells")]
    TooLarge { shape: Vec<usize>, max: usize },
    #[error("file holds {got} data bytes, shape {shape:?} needs {expected}")]
    Length { shape: Vec<usize>, expected: usize, got: usize },
    #[error("cell (x={x}, y={y}) has value {value}; costs must lie in [0, 1] (NaN = unknown)")]
    Value { x: usize, y: usize, value: f64 },
}

/// Decodes a whole `.npy` file held in memory.
pub fn read_cost_grid(bytes: &[u8]) -> Result<CostGridFile, GridFileError> {
    let data_offset = check_preamble(bytes)?;
    let mut reader = bytes;
    let header =
        Header::from_reader(&mut reader).map_err(|e| GridFileError::Format(e.to_string()))?;
    let shape = header.shape.clone();
    let &[height, width] = shape.as_slice() else {
        return Err(GridFileError::Dimensions(shape));
    };
    let descriptor = header.type_descriptor.to_string();
    let item_bytes = match descriptor.trim_matches('\'') {
        "<f4" | ">f4" | "=f4" => 4,
        "<f8" | ">f8" | "=f8" => 8,
        _ => return Err(GridFileError::DType(descriptor)),
    };
    let cells = height.checked_mul(width).filter(|&n| n <= MAX_FILE_CELLS);
    let Some(cells) = cells else {
        return Err(GridFileError::TooLarge { shape, max: MAX_FILE_CELLS });
    };
    if cells == 0 {
        return Err(GridFileError::Empty(shape));
    }
    let got = bytes.len() - data_offset;
    if got != cells * item_bytes {
        return Err(GridFileError::Length { shape, expected: cells * item_bytes, got });
    }
    let format_error = |e: ndarray_npy::ReadNpyError| GridFileError::Format(e.to_string());
    let values: Array2<f64> = if item_bytes == 4 {
        Array2::<f32>::read_npy(bytes).map_err(format_error)?.mapv(f64::from)
    } else {
        Array2::<f64>::read_npy(bytes).map_err(format_error)?
    };
    let mut costs = Vec::with_capacity(cells);
    for y in 0..height {
        for x in 0..width {
            let value = values[[y, x]];
            costs.push(to_cost(value).ok_or(GridFileError::Value { x, y, value })?);
        }
    }
    Ok(CostGridFile { width, height, costs })
}

/// A value in [0, 1] as `f32`, never rounded up to the lethal 1.0; NaN stays NaN.
fn to_cost(value: f64) -> Option<f32> {
    if value.is_nan() {
        return Some(f32::NAN);
    }
    if !(0.0..=1.0).contains(&value) {
        return None;
    }
    let single = value as f32;
    Some(if value < 1.0 && single >= 1.0 { 1.0 - f32::EPSILON / 2.0 } else { single })
}

/// Checks the magic string, version and header length against the bytes present, and the
/// header's nesting, before the header parser allocates or recurses. Returns the data offset.
fn check_preamble(bytes: &[u8]) -> Result<usize, GridFileError> {
    let bad = |m: &str| Err(GridFileError::Format(m.to_string()));
    if bytes.len() < 10 || &bytes[..6] != b"\x93NUMPY" {
        return bad("missing the \\x93NUMPY magic string");
    }
    let (header_len, start) = match bytes[6] {
        1 => (usize::from(u16::from_le_bytes([bytes[8], bytes[9]])), 10),
        2 | 3 if bytes.len() >= 12 => {
            let n = u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]);
            (usize::try_from(n).unwrap_or(usize::MAX), 12)
        }
        2 | 3 => return bad("truncated header"),
        v => return Err(GridFileError::Format(format!("unsupported format version {v}"))),
    };
    if header_len > MAX_HEADER_BYTES {
        return Err(GridFileError::Format(format!("header of {header_len} bytes is too long")));
    }
    let end = start + header_len;
    if end > bytes.len() {
        return bad("truncated header");
    }
    let mut depth = 0usize;
    for &b in &bytes[start..end] {
        match b {
            b'(' | b'[' | b'{' => depth += 1,
            b')' | b']' | b'}' => depth = depth.saturating_sub(1),
            _ => {}
        }
        if depth > MAX_HEADER_NESTING {
            return bad("header nests too deeply");
        }
    }
    Ok(end)
}
