//! Random streams: one generator type, and the forking that makes results independent of
//! thread count (one stream per individual, forked from the master stream before any parallel
//! loop).

use rand::{Rng as _, SeedableRng};

/// The generator of every draw: xoshiro256++ (value-stable across platforms and versions).
pub type Rng = rand_xoshiro::Xoshiro256PlusPlus;

/// A generator from a seed.
pub fn seeded(seed: u64) -> Rng {
    Rng::seed_from_u64(seed)
}

/// `n` independent streams forked from `master`, in a fixed order.
pub fn fork(master: &mut Rng, n: usize) -> Vec<Rng> {
    (0..n)
        .map(|_| Rng::seed_from_u64(master.next_u64()))
        .collect()
}
