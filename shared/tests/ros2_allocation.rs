//! Decoding a hostile ROS 2 payload allocates memory bounded by the payload, not by the
//! lengths it declares: a counting global allocator measures the peak during each decode.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use lac_shared::ros2::msgs::nav_msgs::OccupancyGrid;
use lac_shared::ros2::msgs::sensor_msgs::{CompressedImage, Image};
use lac_shared::ros2::msgs::visualization_msgs::MarkerArray;
use lac_shared::ros2::{decode, encode};

struct Counting;

static CURRENT: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let ptr = unsafe { System.alloc(layout) };
        if !ptr.is_null() {
            let now = CURRENT.fetch_add(layout.size(), Ordering::SeqCst) + layout.size();
            PEAK.fetch_max(now, Ordering::SeqCst);
        }
        ptr
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) };
        CURRENT.fetch_sub(layout.size(), Ordering::SeqCst);
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

fn peak_during(f: impl FnOnce()) -> usize {
    let start = CURRENT.load(Ordering::SeqCst);
    PEAK.store(start, Ordering::SeqCst);
    f();
    PEAK.load(Ordering::SeqCst) - start
}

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
