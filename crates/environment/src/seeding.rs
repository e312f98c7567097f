//! The one place where random-number streams are created.
//!
//! Every random draw of the environment comes from a [`SimRng`] seeded here. Sub-tasks (a map,
//! a current field, an update step, an obstacle) derive their own seed from the parent seed
//! and a stream tag, never from a shared generator consumed in thread order (SPEC §1), so the
//! same seed gives the same environment whatever the order or parallelism of the work.

use rand::SeedableRng;

/// The generator used for all environment draws: xoshiro256++, value-stable across platforms
/// and crate versions.
pub type SimRng = rand_xoshiro::Xoshiro256PlusPlus;

/// SplitMix64 finaliser: a bijective mix of 64 bits.
#[inline]
pub fn mix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Derives the seed of sub-stream `index` of stream `tag` from a parent seed.
///
/// Distinct `(tag, index)` pairs give statistically independent streams.
pub fn derive_seed(parent: u64, tag: &str, index: u64) -> u64 {
    let mut h = mix64(parent ^ 0x5EED_0FA5_u64);
    for b in tag.bytes() {
        h = mix64(h ^ u64::from(b));
    }
    mix64(h ^ mix64(index))
}

/// A generator for sub-stream `index` of stream `tag` of `parent`.
pub fn stream(parent: u64, tag: &str, index: u64) -> SimRng {
    SimRng::seed_from_u64(derive_seed(parent, tag, index))
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::Rng;

    #[test]
    fn streams_are_reproducible_and_distinct() {
        let a: Vec<u64> = (0..4)
            .map(|_| 0)
            .scan(stream(7, "x", 0), |r, _| Some(r.next_u64()))
            .collect();
        let b: Vec<u64> = (0..4)
            .map(|_| 0)
            .scan(stream(7, "x", 0), |r, _| Some(r.next_u64()))
            .collect();
        assert_eq!(a, b);
        assert_ne!(derive_seed(7, "x", 0), derive_seed(7, "x", 1));
        assert_ne!(derive_seed(7, "x", 0), derive_seed(7, "y", 0));
        assert_ne!(derive_seed(7, "x", 0), derive_seed(8, "x", 0));
    }
}
