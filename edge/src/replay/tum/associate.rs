//! Time-stamp association of two stamp lists as the TUM RGB-D tools' `associate.py` does:
//! greedy by smallest difference below a bound, each stamp used once, sorted by the first.

use std::cmp::Ordering;

/// The TUM tools' default bound on the time difference of a pair (s).
pub const DEFAULT_MAX_DIFFERENCE: f64 = 0.02;

/// Pairs `(i, j)` of indices into `first` and `second` whose stamps differ by less than
/// `max_difference`, chosen greedily by increasing difference (ties by first, then second
/// stamp), each index used at most once, returned in order of `first[i]`.
pub fn associate(first: &[f64], second: &[f64], max_difference: f64) -> Vec<(usize, usize)> {
    let mut order: Vec<usize> = (0..second.len()).collect();
    order.sort_by(|&a, &b| second[a].total_cmp(&second[b]).then(a.cmp(&b)));
    let sorted: Vec<f64> = order.iter().map(|&j| second[j]).collect();

    let mut candidates: Vec<(f64, usize, usize)> = Vec::new();
    for (i, &a) in first.iter().enumerate() {
        // `a - b` is monotone in `b` and equals the difference tested below, so the window
        // holds exactly the stamps that can pass that test.
        let start = sorted.partition_point(|&b| a - b >= max_difference);
        for (&b, &j) in sorted[start..].iter().zip(&order[start..]) {
            if b - a >= max_difference {
                break;
            }
            let difference = (a - b).abs();
            if difference < max_difference {
                candidates.push((difference, i, j));
            }
        }
    }
    candidates.sort_by(|x, y| pair_order(first, second, x, y));

    let mut first_used = vec![false; first.len()];
    let mut second_used = vec![false; second.len()];
    let mut pairs = Vec::new();
    for (_, i, j) in candidates {
        if !first_used[i] && !second_used[j] {
            first_used[i] = true;
            second_used[j] = true;
            pairs.push((i, j));
        }
    }
    pairs.sort_by(|x, y| first[x.0].total_cmp(&first[y.0]).then(x.cmp(y)));
    pairs
}

fn pair_order(
    first: &[f64],
    second: &[f64],
    x: &(f64, usize, usize),
    y: &(f64, usize, usize),
) -> Ordering {
    x.0.total_cmp(&y.0)
        .then(first[x.1].total_cmp(&first[y.1]))
        .then(second[x.2].total_cmp(&second[y.2]))
        .then((x.1, x.2).cmp(&(y.1, y.2)))
}
