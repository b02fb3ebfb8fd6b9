//! The `.npy` cost-grid decoder: round trips for float32/float64 grids in either memory
//! order, typed errors for wrong shapes, dtypes, values and sizes, and no panic on
//! corrupted or arbitrary bytes.

use lac_edge::plan::{GridFileError, read_cost_grid};
use ndarray::{Array, Array2, ShapeBuilder};
use ndarray_npy::WriteNpyExt;
use proptest::prelude::*;

fn encode<A: WriteNpyExt>(array: &A) -> Vec<u8> {
    let mut bytes = Vec::new();
    array.write_npy(&mut bytes).expect("in-memory write");
    bytes
}

fn cost_value() -> impl Strategy<Value = f32> {
    prop_oneof![4 => 0.0f32..=1.0, 1 => Just(0.0), 1 => Just(1.0), 1 => Just(f32::NAN)]
}

fn same(a: f32, b: f32) -> bool {
    a == b || (a.is_nan() && b.is_nan())
}

proptest! {
    #[test]
    fn float32_grids_round_trip(
        (h, w, values) in (1usize..30, 1usize..30)
            .prop_flat_map(|(h, w)| (Just(h), Just(w), prop::collection::vec(cost_value(), h * w))),
        fortran in any::<bool>(),
    ) {
        let c_order = Array2::from_shape_vec((h, w), values.clone()).unwrap();
        let array = if fortran {
            let mut f = Array::zeros((h, w).f());
            f.assign(&c_order);
            f
        } else {
            c_order
        };
        let grid = read_cost_grid(&encode(&array)).unwrap();
        prop_assert_eq!((grid.width, grid.height), (w, h));
        for y in 0..h {
            for x in 0..w {
                prop_assert!(same(grid.costs[y * w + x], values[y * w + x]), "cell ({}, {})", x, y);
            }
        }
    }

    #[test]
    fn float64_grids_round_trip(values in prop::collection::vec(0.0f64..=1.0, 12)) {
        let array = Array2::from_shape_vec((3, 4), values.clone()).unwrap();
        let grid = read_cost_grid(&encode(&array)).unwrap();
        for (got, want) in grid.costs.iter().zip(&values) {
            prop_assert!((f64::from(*got) - want).abs() <= 1e-7);
            prop_assert!(*got < 1.0 || *want == 1.0, "{} must not round up to lethal", want);
        }
    }

    #[test]
    fn corrupted_files_never_panic(
        flips in prop::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 1..8),
        cut in any::<prop::sample::Index>(),
        truncate in any::<bool>(),
    ) {
        let array = Array2::<f32>::from_elem((6, 5), 0.25);
        let mut bytes = encode(&array);
        for (at, value) in flips {
            let i = at.index(bytes.len());
            bytes[i] = value;
        }
        if truncate {
            bytes.truncate(cut.index(bytes.len()));
        }
        let _ = read_cost_grid(&bytes);
    }

    #[test]
    fn arbitrary_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..300)) {
        let _ = read_cost_grid(&bytes);
        let mut with_magic = b"\x93NUMPY\x01\x00".to_vec();
        with_magic.extend_from_slice(&bytes);
        let _ = read_cost_grid(&with_magic);
    }
}

#[test]
fn wrong_shapes_dtypes_and_values_are_named() {
    let one_d = Array::from_vec(vec![0.0f32; 4]);
    assert!(
        matches!(read_cost_grid(&encode(&one_d)), Err(GridFileError::Dimensions(s)) if s == vec![4])
    );
    let three_d = Array::<f32, _>::zeros((2, 2, 2));
    assert!(matches!(read_cost_grid(&encode(&three_d)), Err(GridFileError::Dimensions(_))));
    let ints = Array2::<i32>::zeros((2, 2));
    assert!(matches!(read_cost_grid(&encode(&ints)), Err(GridFileError::DType(_))));
    let empty = Array2::<f32>::zeros((0, 3));
    assert!(matches!(read_cost_grid(&encode(&empty)), Err(GridFileError::Empty(_))));
    let mut bad = Array2::<f32>::zeros((2, 3));
    bad[[1, 2]] = 1.5;
    assert_eq!(read_cost_grid(&encode(&bad)), Err(GridFileError::Value { x: 2, y: 1, value: 1.5 }));
    bad[[1, 2]] = f32::NEG_INFINITY;
    assert!(matches!(read_cost_grid(&encode(&bad)), Err(GridFileError::Value { x: 2, y: 1, .. })));
    let good = encode(&Array2::<f32>::zeros((2, 3)));
    assert!(matches!(read_cost_grid(&good[..good.len() - 1]), Err(GridFileError::Length { .. })));
    assert!(matches!(read_cost_grid(b"not numpy"), Err(GridFileError::Format(_))));
}

#[test]
fn a_header_claiming_a_huge_grid_is_refused_before_allocating() {
    let header = "{'descr': '<f4', 'fortran_order': False, 'shape': (100000, 100000), }";
    let mut bytes = b"\x93NUMPY\x01\x00".to_vec();
    let padded = format!("{header:<117}\n");
    bytes.extend_from_slice(&(padded.len() as u16).to_le_bytes());
    bytes.extend_from_slice(padded.as_bytes());
    bytes.extend_from_slice(&[0; 16]);
    assert!(matches!(read_cost_grid(&bytes), Err(GridFileError::TooLarge { .. })));
    let nested = format!("{:<117}\n", "[".repeat(100));
    let mut bytes = b"\x93NUMPY\x01\x00".to_vec();
    bytes.extend_from_slice(&(nested.len() as u16).to_le_bytes());
    bytes.extend_from_slice(nested.as_bytes());
    assert!(matches!(read_cost_grid(&bytes), Err(GridFileError::Format(_))));
}
