//! Decoding a hostile ROS 2 payload allocates memory bounded by the payload, not by the
//! lengths it declares: a counting global allocator measures the peak during each decode.

use lac_shared::ros2::msgs::nav_msgs::OccupancyGrid;
use lac_shared::ros2::msgs::sensor_msgs::{CompressedImage, Image};
use lac_shared::ros2::msgs::visualization_msgs::MarkerArray;
use lac_shared::ros2::{decode, encode};

mod counting_alloc;
use counting_alloc::peak_during;

/// Replaces the `u32` length 4 + `len` bytes before the end with `value`.
fn with_length(mut bytes: Vec<u8>, tail: usize, value: u32) -> Vec<u8> {
    let at = bytes.len() - tail - 4;
    bytes[at..at + 4].copy_from_slice(&value.to_le_bytes());
    bytes
}

#[test]
fn hostile_lengths_allocate_little() {
    // Parse the embedded definitions before measuring.
    let image = Image { data: vec![7; 16], ..Image::default() };
    let valid = encode(&image).unwrap();
    assert_eq!(decode::<Image>(&valid).unwrap(), image);

    let hostile = [
        with_length(valid.clone(), 16, u32::MAX),
        with_length(
            encode(&CompressedImage { data: vec![1; 8], ..Default::default() }).unwrap(),
            8,
            0xFFFF_FF00,
        ),
        with_length(
            encode(&OccupancyGrid { data: vec![1; 8], ..Default::default() }).unwrap(),
            8,
            u32::MAX,
        ),
        with_length(encode(&MarkerArray::default()).unwrap(), 0, u32::MAX),
    ];
    for bytes in hostile {
        let peak = peak_during(|| {
            assert!(decode::<Image>(&bytes).is_err() || bytes == valid);
            let _ = decode::<CompressedImage>(&bytes);
            let _ = decode::<OccupancyGrid>(&bytes);
            let _ = decode::<MarkerArray>(&bytes);
        });
        assert!(peak < 64 * 1024, "peak {peak} bytes decoding {} hostile bytes", bytes.len());
    }
}
