//! [`LANES`] samples' random streams side by side, and their unit deviates.
//!
//! Each lane is exactly one sample's stream of [`super::sampler`]: the xoshiro256++ generator
//! of `rand_xoshiro` seeded with `key(S, i)` through SplitMix64 (its four state words are the
//! first four SplitMix64 outputs of the key). Here the eight states are held structure of
//! arrays, so that one step advances every lane with the same instructions (vectorised by the
//! compiler), and the deviates are drawn for all lanes at once:
//!
//! * **normal**: `rand_distr`'s ziggurat (`StandardNormal`, Marsaglia and Tsang, *J. Stat.
//!   Softw.* 5, 2000, with 256 layers). One output `b` gives the layer `i = b & 255` and
//!   `u ∈ [-1, 1)` from its top 52 bits; `x = u x_i` is accepted when `|x| < x_{i+1}`
//!   (about 99% of draws). That common case is computed here for every lane, from a copy of the
//!   table ([`super::ziggurat_table`]). A lane whose draw is not accepted is handed to
//!   `rand_distr::StandardNormal` as a generator whose next output is the one just drawn, so
//!   that it draws that output again and goes on (the base strip's tail, the wedges, the
//!   retries) as it always does;
//! * **uniform**: `√3 (2u - 1)`, `u` the top 53 bits of one output over `2^53`.
//!
//! A lane's numbers are therefore bit for bit those of `StandardNormal.sample(&mut rng)` (or
//! the uniform formula) on that sample's own generator, in the same order; the tests hold it to
//! that on hundreds of thousands of deviates, rejections and tails included. Nothing depends on
//! the other lanes.
//!
//! Written by hand because the generators and the distribution, which are `rand_xoshiro`'s and
//! `rand_distr`'s, are one sample at a time there: the Monte Carlo draws 58 to 82 deviates for
//! every sample, and one at a time they were a third of its time.

use std::convert::Infallible;

use rand::TryRng;
use rand_distr::{Distribution as _, StandardNormal};

use super::ziggurat_table::ZIG_NORM_X;
use crate::fast::lanes::{Backend, LANES, Lanes, dispatch};

/// SplitMix64's increment (as in `rand_xoshiro::SplitMix64`).
const PHI: u64 = 0x9E37_79B9_7F4A_7C15;

/// Eight xoshiro256++ generators, word-major: `s[w][l]` is word `w` of lane `l`.
#[derive(Debug, Clone)]
pub struct Streams {
    s: [[u64; LANES]; 4],
}

impl Streams {
    /// The generators that `rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(keys[l])` gives.
    pub fn from_keys(keys: [u64; LANES]) -> Self {
        let mut s = [[0; LANES]; 4];
        for (l, &key) in keys.iter().enumerate() {
            let mut x = key;
            for word in s.iter_mut() {
                x = x.wrapping_add(PHI);
                word[l] = super::sampler::mix64(x);
            }
            // `rand_xoshiro` replaces an all-zero seed; SplitMix64's four outputs are four
            // values of a bijection at distinct points, so at most one of them is zero.
            debug_assert!(s.iter().any(|w| w[l] != 0));
        }
        Self { s }
    }

    /// One output of every lane (xoshiro256++'s step).
    #[inline(always)]
    fn step(&mut self) -> [u64; LANES] {
        std::array::from_fn(|l| self.step_lane(l))
    }

    /// One output of lane `l` (xoshiro256++'s step on its four words).
    #[inline(always)]
    fn step_lane(&mut self, l: usize) -> u64 {
        let [s0, s1, s2, s3] = &mut self.s;
        let out = s0[l]
            .wrapping_add(s3[l])
            .rotate_left(23)
            .wrapping_add(s0[l]);
        let t = s1[l] << 17;
        s2[l] ^= s0[l];
        s3[l] ^= s1[l];
        s1[l] ^= s2[l];
        s0[l] ^= s3[l];
        s2[l] ^= t;
        s3[l] = s3[l].rotate_left(45);
        out
    }

    /// Fills `out[d][l]` with lane `l`'s next standard normal deviates, `d` in order.
    pub fn normals(&mut self, out: &mut [Lanes]) {
        normals_dispatch(Backend::detect(), self, out);
    }

    /// Fills `out[d][l]` with lane `l`'s next unit-variance uniform deviates `√3 (2u - 1)`.
    pub fn uniforms(&mut self, out: &mut [Lanes]) {
        let scale = 3f64.sqrt();
        for row in out.iter_mut() {
            let bits = self.step();
            for l in 0..LANES {
                let u = (bits[l] >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
                row[l] = scale * (2.0 * u - 1.0);
            }
        }
    }
}

/// [`Streams::normals`], compiled per instruction set ([`dispatch`]: the generators' 64-bit
/// integer steps and the table look-ups vectorise with AVX2; the numbers do not depend on the
/// instruction set, there being no floating-point operation but one correctly rounded
/// product).
#[inline(always)]
fn normals_kernel<const FMA: bool>(streams: &mut Streams, out: &mut [Lanes]) {
    for row in out.iter_mut() {
        let bits = streams.step();
        let mut rejected = 0u32;
        for l in 0..LANES {
            let i = (bits[l] & 0xff) as usize;
            let u = f64::from_bits((bits[l] >> 12) | 0x4000_0000_0000_0000) - 3.0;
            row[l] = u * ZIG_NORM_X[i];
            rejected |= u32::from(row[l].abs() >= ZIG_NORM_X[i + 1]) << l;
        }
        while rejected != 0 {
            let l = rejected.trailing_zeros() as usize;
            rejected &= rejected - 1;
            row[l] = StandardNormal.sample(&mut Lane {
                streams,
                lane: l,
                pending: Some(bits[l]),
            });
        }
    }
}

dispatch!(fn normals_dispatch => normals_kernel(streams: &mut Streams, out: &mut [Lanes]));

/// One lane of [`Streams`] as a generator of its own (for `rand_distr`'s slow paths), its
/// first output `pending` when set (an output already taken from the lane).
struct Lane<'a> {
    streams: &'a mut Streams,
    lane: usize,
    pending: Option<u64>,
}

impl Lane<'_> {
    fn next(&mut self) -> u64 {
        if let Some(bits) = self.pending.take() {
            return bits;
        }
        self.streams.step_lane(self.lane)
    }
}

impl TryRng for Lane<'_> {
    type Error = Infallible;

    fn try_next_u32(&mut self) -> Result<u32, Infallible> {
        Ok((self.next() >> 32) as u32)
    }

    fn try_next_u64(&mut self) -> Result<u64, Infallible> {
        Ok(self.next())
    }

    fn try_fill_bytes(&mut self, dst: &mut [u8]) -> Result<(), Infallible> {
        for chunk in dst.chunks_mut(8) {
            let bytes = self.next().to_le_bytes();
            chunk.copy_from_slice(&bytes[..chunk.len()]);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::uncertainty::sampler::{sample_stream, stream_key};
    use rand::Rng;

    fn keys(first: u64) -> [u64; LANES] {
        std::array::from_fn(|l| first.wrapping_mul(0x2545_F491_4F6C_DD1D) ^ (l as u64 * 977))
    }

    #[test]
    fn each_lane_is_rand_xoshiro_seeded_from_its_key() {
        use rand::SeedableRng;
        for first in 0..50 {
            let k = keys(first);
            let mut streams = Streams::from_keys(k);
            let mut reference: Vec<_> = k
                .iter()
                .map(|&key| rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(key))
                .collect();
            for _ in 0..40 {
                let got = streams.step();
                for l in 0..LANES {
                    assert_eq!(got[l], reference[l].next_u64());
                }
            }
        }
    }

    /// Every deviate, rejections and tail draws included, equals `rand_distr`'s on the sample's
    /// own stream; a batch of 8 x 82 rows meets a rejected draw in most batches.
    #[test]
    fn normals_are_rand_distr_standard_normal_bit_for_bit() {
        let (mut rejections, mut tails) = (0, 0);
        for batch in 0..600u64 {
            let indices: [u64; LANES] = std::array::from_fn(|l| batch * LANES as u64 + l as u64);
            let k = indices.map(|i| stream_key(7, i));
            let mut streams = Streams::from_keys(k);
            let mut got = [[0.0; LANES]; 82];
            streams.normals(&mut got);
            for (l, &index) in indices.iter().enumerate() {
                let mut rng = sample_stream(7, index);
                for row in &got {
                    // Which path the draw takes: the common case uses its first output alone.
                    let first = rng.clone().next_u64();
                    let i = (first & 0xff) as usize;
                    let u = f64::from_bits((first >> 12) | 0x4000_0000_0000_0000) - 3.0;
                    if (u * ZIG_NORM_X[i]).abs() >= ZIG_NORM_X[i + 1] {
                        rejections += 1;
                        tails += usize::from(i == 0);
                    }
                    let want: f64 = StandardNormal.sample(&mut rng);
                    assert_eq!(row[l].to_bits(), want.to_bits(), "sample {index}");
                }
            }
        }
        assert!(
            rejections > 1000 && tails > 5,
            "{rejections} rejections, {tails} tails"
        );
    }

    #[test]
    fn uniforms_are_the_top_53_bits_scaled() {
        let k = keys(3);
        let mut streams = Streams::from_keys(k);
        let mut got = [[0.0; LANES]; 30];
        streams.uniforms(&mut got);
        for (l, &key) in k.iter().enumerate() {
            use rand::SeedableRng;
            let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(key);
            for row in &got {
                let u = (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
                assert_eq!(row[l], 3f64.sqrt() * (2.0 * u - 1.0));
            }
        }
    }
}
