//! Reads a JPEG's frame size from its markers without decoding it, so wire validation can
//! check that a JPEG colour image or keyframe matches its declared size cheaply.
//! The scanner is bounds-checked at every step and never panics on arbitrary bytes.

/// Width and height from the first start-of-frame marker, or why they cannot be read.
pub fn jpeg_dimensions(data: &[u8]) -> Result<(u16, u16), &'static str> {
    if data.len() < 2 || data[0] != 0xFF || data[1] != 0xD8 {
        return Err("missing JPEG start-of-image marker");
    }
    let mut i = 2;
    loop {
        // Markers may be preceded by any number of 0xFF fill bytes.
        if *data.get(i).ok_or("ends before a frame header")? != 0xFF {
            return Err("expected a JPEG marker");
        }
        while data.get(i) == Some(&0xFF) {
            i += 1;
        }
        let marker = *data.get(i).ok_or("ends inside a marker")?;
        i += 1;
        match marker {
            // Standalone markers carry no length.
            0x01 | 0xD0..=0xD7 => continue,
            0xD8 => return Err("nested start-of-image marker"),
            0xD9 | 0xDA => return Err("no frame header before the image data"),
            _ => {}
        }
        let len_bytes = data.get(i..i + 2).ok_or("ends inside a segment length")?;
        let len = usize::from(u16::from_be_bytes([len_bytes[0], len_bytes[1]]));
        if len < 2 {
            return Err("segment length below 2");
        }
        let segment = data.get(i + 2..i + len).ok_or("segment runs past the end")?;
        let is_frame_header =
            matches!(marker, 0xC0..=0xCF) && !matches!(marker, 0xC4 | 0xC8 | 0xCC);
        if is_frame_header {
            if segment.len() < 5 {
                return Err("frame header too short");
            }
            let height = u16::from_be_bytes([segment[1], segment[2]]);
            let width = u16::from_be_bytes([segment[3], segment[4]]);
            if width == 0 || height == 0 {
                return Err("frame header declares a zero size");
            }
            return Ok((width, height));
        }
        i += len;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_a_hand_built_header() {
        // SOI, APP0 (length 4), SOF0 with height 480 and width 640.
        let data = [
            0xFF, 0xD8, 0xFF, 0xE0, 0x00, 0x04, 0x00, 0x00, 0xFF, 0xFF, 0xC0, 0x00, 0x08, 0x08,
            0x01, 0xE0, 0x02, 0x80, 0x03,
        ];
        assert_eq!(jpeg_dimensions(&data), Ok((640, 480)));
    }

    #[test]
    fn rejects_non_jpeg_and_truncated_data() {
        assert!(jpeg_dimensions(b"").is_err());
        assert!(jpeg_dimensions(b"\x89PNG").is_err());
        assert!(jpeg_dimensions(&[0xFF, 0xD8]).is_err());
        assert!(jpeg_dimensions(&[0xFF, 0xD8, 0xFF, 0xC0, 0x00, 0x08, 0x08]).is_err());
        assert!(jpeg_dimensions(&[0xFF, 0xD8, 0xFF, 0xDA, 0x00, 0x02]).is_err());
        assert!(jpeg_dimensions(&[0xFF, 0xD8, 0xFF, 0xE0, 0x00, 0x01]).is_err());
    }
}
