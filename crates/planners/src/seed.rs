//! Portable per-trial seeds.

const GOLDEN_GAMMA: u64 = 0x9e37_79b9_7f4a_7c15;

/// SplitMix64's output function (a bijection on u64).
#[inline]
pub fn splitmix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// The seed of trial `trial` of an experiment seeded with `experiment_seed`.
///
/// A pure function of its arguments (SplitMix64 mixing of the mixed experiment seed plus
/// `trial` golden-ratio increments), so a trial's seed does not depend on thread count or
/// order. Distinct trials of one experiment always get distinct seeds.
#[inline]
pub fn trial_seed(experiment_seed: u64, trial: u64) -> u64 {
    splitmix64(
        splitmix64(experiment_seed).wrapping_add(trial.wrapping_add(1).wrapping_mul(GOLDEN_GAMMA)),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splitmix_reference_values() {
        // The first outputs of the reference SplitMix64 generator seeded with 0
        // (state += gamma, then the output function).
        assert_eq!(splitmix64(GOLDEN_GAMMA), 0xe220_a839_7b1d_cdaf);
        assert_eq!(
            splitmix64(GOLDEN_GAMMA.wrapping_mul(2)),
            0x6e78_9e6a_a1b9_65f4
        );
    }

    #[test]
    fn trial_seeds_are_distinct_and_depend_on_both_inputs() {
        let seeds: std::collections::HashSet<u64> = (0..10_000).map(|k| trial_seed(1, k)).collect();
        assert_eq!(seeds.len(), 10_000);
        assert_ne!(trial_seed(1, 0), trial_seed(2, 0));
        assert_ne!(trial_seed(0, 0), 0);
        // Pinned (computed independently in Python), so a change of the mixing, which would
        // change every report, is noticed.
        assert_eq!(trial_seed(1, 0), 0xbfef_8030_ddc2_d772);
        assert_eq!(trial_seed(1, 1), 0x5f55_2ce4_82f2_aa47);
    }
}
