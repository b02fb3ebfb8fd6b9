//! The JPEG size reader agrees with a real encoder (the `image` crate) on images of
//! random sizes, and a keyframe carrying such a JPEG validates.

use image::codecs::jpeg::JpegEncoder;
use image::{ExtendedColorType, ImageEncoder};
use lac_shared::jpeg::jpeg_dimensions;
use lac_shared::{KeyframeRequest, Limits};
use proptest::prelude::*;

fn encode_jpeg(width: u32, height: u32, quality: u8, seed: u8) -> Vec<u8> {
    let pixels: Vec<u8> =
        (0..width * height * 3).map(|i| (i as u8).wrapping_mul(31).wrapping_add(seed)).collect();
    let mut out = Vec::new();
    JpegEncoder::new_with_quality(&mut out, quality)
        .write_image(&pixels, width, height, ExtendedColorType::Rgb8)
        .unwrap();
    out
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn matches_the_encoder(width in 1u32..300, height in 1u32..300, quality in 10u8..100, seed: u8) {
        let data = encode_jpeg(width, height, quality, seed);
        prop_assert_eq!(jpeg_dimensions(&data), Ok((width as u16, height as u16)));
        let request = KeyframeRequest {
            robot_id: "go1".into(),
            seq: 1,
            stamp: 0.0,
            jpeg: data,
            previous_labels: vec![],
            annotations: vec![],
            sign_texts: vec![],
        };
        prop_assert_eq!(request.image_size(), Ok((width, height)));
        let bytes = request.encode().unwrap();
        prop_assert_eq!(KeyframeRequest::decode(&bytes, &Limits::default()), Ok(request));
    }
}
