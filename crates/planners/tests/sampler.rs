//! The mixed control sampler: its mixing probability, the uniformity of both parts, bounds.

use nalgebra::{SVector, Vector1, Vector2};
use ocp::BoxBounds;
use planners::{DrawKind, MixedControlSampler};
use proptest::prelude::*;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

const DRAWS: usize = 100_000;

/// Upper 0.1% points of the chi-square distribution (significance 0.001), by degrees of
/// freedom, from standard tables.
fn chi2_crit_0001(df: usize) -> f64 {
    match df {
        5 => 20.515,
        6 => 22.458,
        9 => 27.877,
        _ => panic!("no table entry for {df} degrees of freedom"),
    }
}

fn chi2(counts: &[usize], expected: f64) -> f64 {
    counts
        .iter()
        .map(|&c| (c as f64 - expected).powi(2) / expected)
        .sum()
}

fn sampler(lo: f64, hi: f64) -> MixedControlSampler<1> {
    MixedControlSampler::new(BoxBounds::new(Vector1::new(lo), Vector1::new(hi))).unwrap()
}

#[test]
fn continuous_fraction_is_p_within_4_sigma() {
    let s = sampler(-3.0, 3.0);
    for (seed, p) in [(1, 0.5), (2, 0.1), (3, 0.9), (4, 0.0), (5, 1.0)] {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let continuous = (0..DRAWS)
            .filter(|_| s.sample(p, &mut rng).1 == DrawKind::Continuous)
            .count();
        let frac = continuous as f64 / DRAWS as f64;
        let sigma = (p * (1.0 - p) / DRAWS as f64).sqrt();
        eprintln!("p = {p}: continuous fraction {frac:.5} (sigma {sigma:.5})");
        assert!((frac - p).abs() <= 4.0 * sigma, "p = {p}: fraction {frac}");
    }
}

/// The larger p, the more continuous draws: the pseudocode's and the text's assignment of p,
/// not formula (3)'s.
#[test]
fn p_is_the_probability_of_a_continuous_draw() {
    let s = sampler(-3.0, 3.0);
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let non_integer = (0..10_000)
        .filter(|_| s.sample(0.9, &mut rng).0[0].fract() != 0.0)
        .count();
    assert!(
        non_integer > 8_500,
        "{non_integer} non-integer draws of 10000 at p = 0.9"
    );
}

#[test]
fn integer_draws_are_uniform_chi_square() {
    // [-3, 3]: 7 values; [-2.5, 3.7]: {-2, ..., 3}, 6 values.
    for (seed, lo, hi) in [(11, -3.0, 3.0), (12, -2.5, 3.7)] {
        let s = sampler(lo, hi);
        let (ilo, ihi) = s.integer_range(0).unwrap();
        assert_eq!((ilo, ihi), (f64::ceil(lo) as i64, f64::floor(hi) as i64));
        let k = (ihi - ilo + 1) as usize;
        let mut counts = vec![0; k];
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        for _ in 0..DRAWS {
            let u = s.integer(&mut rng)[0];
            assert_eq!(u.fract(), 0.0);
            assert!(u >= lo && u <= hi);
            counts[(u as i64 - ilo) as usize] += 1;
        }
        let x2 = chi2(&counts, DRAWS as f64 / k as f64);
        eprintln!(
            "[{lo}, {hi}]: counts {counts:?}, chi2 = {x2:.2} (df {})",
            k - 1
        );
        assert!(
            x2 < chi2_crit_0001(k - 1),
            "chi2 {x2} with counts {counts:?}"
        );
    }
}

#[test]
fn continuous_draws_are_uniform_chi_square() {
    let s = sampler(-3.0, 3.0);
    let mut rng = ChaCha8Rng::seed_from_u64(13);
    let mut counts = [0; 10];
    for _ in 0..DRAWS {
        let u = s.continuous(&mut rng)[0];
        counts[(((u + 3.0) / 0.6) as usize).min(9)] += 1;
    }
    let x2 = chi2(&counts, DRAWS as f64 / 10.0);
    eprintln!("continuous: chi2 = {x2:.2} (df 9)");
    assert!(x2 < chi2_crit_0001(9), "chi2 {x2} with counts {counts:?}");
}

/// One coin per control vector: a draw is either all integers or all continuous.
#[test]
fn one_coin_per_control_vector() {
    let b = BoxBounds::new(Vector2::new(-2.0, -5.0), Vector2::new(2.0, 1.0));
    let s = MixedControlSampler::new(b).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    for _ in 0..10_000 {
        let (u, kind) = s.sample(0.5, &mut rng);
        assert!(b.contains(&u));
        let integers = u.iter().filter(|v| v.fract() == 0.0).count();
        match kind {
            DrawKind::Integer => assert_eq!(integers, 2),
            DrawKind::Continuous => assert_eq!(integers, 0),
        }
    }
}

fn within(u: &SVector<f64, 2>, lo: [f64; 2], hi: [f64; 2]) -> bool {
    (0..2).all(|i| u[i] >= lo[i] && u[i] <= hi[i])
}

proptest! {
    /// Every draw lies inside the bounds, whatever the bounds and p.
    #[test]
    fn every_draw_is_inside_the_bounds(
        lo0 in -10.0..5.0f64, w0 in 1.0..8.0f64,
        lo1 in -1e3..1e3f64, w1 in 1.0..1e3f64,
        p in 0.0..=1.0f64, seed in any::<u64>(),
    ) {
        let (lo, hi) = ([lo0, lo1], [lo0 + w0, lo1 + w1]);
        let s = MixedControlSampler::new(BoxBounds::new(Vector2::from(lo), Vector2::from(hi))).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        for _ in 0..200 {
            let (u, _) = s.sample(p, &mut rng);
            prop_assert!(within(&u, lo, hi), "{u:?} outside {lo:?}..{hi:?}");
        }
    }
}
