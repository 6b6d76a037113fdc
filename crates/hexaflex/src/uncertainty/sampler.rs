//! One random stream per sample, and the sample's as-built parts.
//!
//! # Streams
//!
//! Sample `i` of seed `S` draws from its own xoshiro256++ generator (Blackman and Vigna,
//! *ACM Trans. Math. Softw.* 47, 2021; `rand_xoshiro`), seeded through SplitMix64 with
//!
//! ```text
//! key(S, i) = mix(mix(S) + γ (i + 1)),    γ = 0x9E3779B97F4A7C15
//! ```
//!
//! (`mix` is SplitMix64's finaliser, a bijection of `u64`). A sample's numbers therefore depend
//! on `(S, i)` only: not on the thread that draws them, nor on the other samples, which is what
//! makes a run reproducible whatever the number of threads.
//!
//! # Draws
//!
//! Each sample draws [`DRAWS`] unit deviates `z` in a fixed layout, whether or not the
//! corresponding tolerance is zero, so that changing one tolerance leaves every other
//! parameter's errors unchanged (common random numbers: comparisons between tolerance sets are
//! not blurred by resampling). Normal deviates use the ziggurat of `rand_distr`
//! (`StandardNormal`); uniform ones are `√3 (2u - 1)` with `u` the top 53 bits of one output.
//!
//! ```text
//! 0..6    leg stiffness, legs 1-6          24..42  platform points, leg-major, x y z
//! 6..24   base points, leg-major, x y z    42..48  leg lengths, legs 1-6
//! 48      mass      49..55  inertia xx yy zz xy xz yz      55..58  centre of mass x y z
//! ```
//!
//! When a leg-term tolerance (bending, joints, strut mass, preload) is set, the same stream goes
//! on with [`LEG_TERM_DRAWS`] more, which leaves the first [`DRAWS`] unchanged:
//!
//! ```text
//! 58..64  bending factors   64..70  joint factors   70..76  strut mass factors   76..82  preloads
//! ```

use rand::{Rng, SeedableRng};
use rand_distr::{Distribution as _, StandardNormal};
use rand_xoshiro::Xoshiro256PlusPlus;

use super::streams::Streams;
use crate::fast::lanes::Lanes;
use crate::fast::{LANES, SampleLanes, SampleParameters};
use crate::geometry::LEG_COUNT;
use crate::inertia::{InertiaError, TRIANGLE_TOLERANCE, check_inertia};
use crate::leg::AxialStiffness;
use crate::math::symmetric3;
use crate::model::{Distribution, Model, Tolerances};

/// Unit deviates drawn per sample.
pub const DRAWS: usize = 58;

/// Unit deviates drawn after [`DRAWS`] when a leg-term tolerance is set.
pub const LEG_TERM_DRAWS: usize = 24;

/// SplitMix64's increment, the golden ratio in 64-bit fixed point.
const GAMMA: u64 = 0x9E37_79B9_7F4A_7C15;

/// SplitMix64's output function (Steele, Lea and Flood, *OOPSLA* 2014).
pub fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The key of sample `index` of `seed`, `key(S, i)` above.
pub fn stream_key(seed: u64, index: u64) -> u64 {
    mix64(mix64(seed).wrapping_add(GAMMA.wrapping_mul(index.wrapping_add(1))))
}

/// The generator of sample `index` of `seed`.
pub fn sample_stream(seed: u64, index: u64) -> Xoshiro256PlusPlus {
    Xoshiro256PlusPlus::seed_from_u64(stream_key(seed, index))
}

/// Why a sample's parts are physically impossible.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SampleFailure {
    /// A leg's as-built length is not positive.
    #[error("leg {leg}: length {length_m:.6e} m is not positive (leg too short)")]
    LegTooShort {
        /// The leg, from 1.
        leg: usize,
        /// Its as-built length (m).
        length_m: f64,
    },
    /// A leg's as-built stiffness is not positive.
    #[error("leg {leg}: axial stiffness {stiffness_n_per_m:.6e} N/m is not positive")]
    NonPositiveStiffness {
        /// The leg, from 1.
        leg: usize,
        /// Its as-built stiffness (N/m).
        stiffness_n_per_m: f64,
    },
    /// The platform's mass is not positive.
    #[error("platform mass {mass_kg:.6e} kg is not positive")]
    NonPositiveMass {
        /// The sampled mass (kg).
        mass_kg: f64,
    },
    /// The inertia tensor is not physical.
    #[error("platform inertia: {0}")]
    Inertia(InertiaError),
    /// The legs cannot reach their attachment points.
    #[error(
        "the parts do not assemble: the legs cannot reach their attachment points (leg-length residual {residual_m:.3e} m)"
    )]
    Unassembled {
        /// Where the assembly stopped (m).
        residual_m: f64,
    },
    /// The stiffness leaves a motion unrestrained.
    #[error("singular stiffness: smallest to largest eigenvalue {ratio:.3e}")]
    SingularStiffness {
        /// `λ_min / λ_max`.
        ratio: f64,
    },
    /// The eigen-solver hit its sweep limit.
    #[error("the eigen-solver did not converge")]
    NotConverged,
    /// A leg's bending, joint or strut-mass factor `1 + σ z` is negative.
    #[error("leg {leg}: {term} factor {factor:.6e} is negative")]
    NegativeLegTerm {
        /// The leg, from 1.
        leg: usize,
        /// Which term.
        term: &'static str,
        /// The factor drawn.
        factor: f64,
    },
}

/// The kinds of [`SampleFailure`], for counting.
pub const FAILURE_KINDS: [&str; 8] = [
    "leg_too_short",
    "non_positive_stiffness",
    "non_positive_mass",
    "inertia",
    "unassembled",
    "singular_stiffness",
    "not_converged",
    "negative_leg_term",
];

impl SampleFailure {
    /// The index of this failure's kind in [`FAILURE_KINDS`].
    pub fn kind(&self) -> usize {
        match self {
            Self::LegTooShort { .. } => 0,
            Self::NonPositiveStiffness { .. } => 1,
            Self::NonPositiveMass { .. } => 2,
            Self::Inertia(_) => 3,
            Self::Unassembled { .. } => 4,
            Self::SingularStiffness { .. } => 5,
            Self::NotConverged => 6,
            Self::NegativeLegTerm { .. } => 7,
        }
    }
}

/// A leg's stiffness as a function of its length.
#[derive(Debug, Clone, Copy)]
enum LegLaw {
    /// `k` given.
    Direct(f64),
    /// `k = E A / l`, with `E A` (N).
    Beam(f64),
}

/// Draws samples of one model's as-built parts.
#[derive(Debug, Clone)]
pub struct Sampler {
    nominal: SampleParameters,
    laws: [LegLaw; LEG_COUNT],
    /// For each leg end (base ends 0-5, platform ends 6-11), the first leg end at the same
    /// nominal point: coincident points share their errors.
    owner: [usize; 2 * LEG_COUNT],
    tolerances: Tolerances,
    seed: u64,
}

impl Sampler {
    /// A sampler of `model`'s parts, whose nominal values are `nominal`.
    pub fn new(
        model: &Model,
        nominal: &SampleParameters,
        tolerances: Tolerances,
        seed: u64,
    ) -> Self {
        let laws = model.legs.map(|leg| match leg.axial {
            AxialStiffness::Direct { stiffness_n_per_m } => LegLaw::Direct(stiffness_n_per_m),
            AxialStiffness::Beam {
                youngs_modulus_pa,
                cross_section_m2,
            } => LegLaw::Beam(youngs_modulus_pa * cross_section_m2),
        });
        let ends: [[f64; 3]; 2 * LEG_COUNT] = std::array::from_fn(|e| {
            if e < LEG_COUNT {
                nominal.base_points_m[e]
            } else {
                nominal.platform_points_m[e - LEG_COUNT]
            }
        });
        // Within the base ends and within the platform ends (they are points of two bodies).
        let owner = std::array::from_fn(|e| {
            let first = e - e % LEG_COUNT;
            (first..e).find(|&f| ends[f] == ends[e]).unwrap_or(e)
        });
        Self {
            nominal: *nominal,
            laws,
            owner,
            tolerances,
            seed,
        }
    }

    /// The tolerances sampled.
    pub fn tolerances(&self) -> &Tolerances {
        &self.tolerances
    }

    /// The seed.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// The [`DRAWS`] unit deviates of sample `index`.
    pub fn deviates(&self, index: u64) -> [f64; DRAWS] {
        let mut rng = sample_stream(self.seed, index);
        let mut z = [0.0; DRAWS];
        self.fill(&mut rng, &mut z);
        z
    }

    /// The [`DRAWS`] unit deviates of sample `index` and the [`LEG_TERM_DRAWS`] after them
    /// (zero when no leg-term tolerance is set).
    pub fn all_deviates(&self, index: u64) -> ([f64; DRAWS], [f64; LEG_TERM_DRAWS]) {
        let mut rng = sample_stream(self.seed, index);
        let mut z = [0.0; DRAWS];
        self.fill(&mut rng, &mut z);
        let mut more = [0.0; LEG_TERM_DRAWS];
        if self.has_leg_terms() {
            self.fill(&mut rng, &mut more);
        }
        (z, more)
    }

    fn fill(&self, rng: &mut Xoshiro256PlusPlus, z: &mut [f64]) {
        match self.tolerances.distribution {
            Distribution::Normal => {
                for v in z.iter_mut() {
                    *v = StandardNormal.sample(rng);
                }
            }
            Distribution::Uniform => {
                let scale = 3f64.sqrt();
                for v in z.iter_mut() {
                    let u = (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
                    *v = scale * (2.0 * u - 1.0);
                }
            }
        }
    }

    /// Sample `index`'s as-built parts, and the first reason they are impossible, if any.
    pub fn draw(&self, index: u64) -> (SampleParameters, Result<(), SampleFailure>) {
        let (z, more) = self.all_deviates(index);
        // Lane 0 of a batch: the parts are built and checked by the batch's code, once.
        let mut rows = [[0.0; LANES]; DRAWS + LEG_TERM_DRAWS];
        for (row, &v) in rows.iter_mut().zip(z.iter().chain(&more)) {
            row[0] = v;
        }
        let mut x = SampleLanes::splat(&self.nominal);
        self.build_lanes(&rows[..self.rows()], &mut x);
        (x.lane(0), self.check(&x, 0))
    }

    /// Samples `first .. first + LANES` at once, side by side: lane `l` of `x` gets what
    /// [`Self::draw`] gives for sample `first + l` (the same numbers, bit for bit: the deviates
    /// drawn side by side by [`Streams`], the parts by the same operations lane by lane), and
    /// `checks[l]` its check. A lane whose parts are impossible holds the nominal parts (so that
    /// it cannot slow its batch down).
    pub fn draw_lanes(
        &self,
        first: u64,
        x: &mut SampleLanes,
        checks: &mut [Result<(), SampleFailure>; LANES],
    ) {
        let keys = std::array::from_fn(|l| stream_key(self.seed, first.wrapping_add(l as u64)));
        let mut streams = Streams::from_keys(keys);
        let mut z = [[0.0; LANES]; DRAWS + LEG_TERM_DRAWS];
        let z = &mut z[..self.rows()];
        match self.tolerances.distribution {
            Distribution::Normal => streams.normals(z),
            Distribution::Uniform => streams.uniforms(z),
        }
        self.build_lanes(z, x);
        for (l, check) in checks.iter_mut().enumerate() {
            *check = self.check(x, l);
            if check.is_err() {
                x.set_lane(l, &self.nominal);
            }
        }
    }

    /// Every lane's as-built parts, from the deviates `z[d][lane]` (the leg terms' rows after
    /// [`DRAWS`], when drawn) and the nominal parts: each lane's numbers depend on its own
    /// deviates only.
    fn build_lanes(&self, z: &[Lanes], x: &mut SampleLanes) {
        let t = &self.tolerances;
        let n = &self.nominal;
        let shifted = |nominal: f64, tol: f64, z: &Lanes| z.map(|zl| nominal + tol * zl);
        let scaled = |nominal: f64, tol: f64, z: &Lanes| z.map(|zl| nominal * (1.0 + tol * zl));
        for e in 0..2 * LEG_COUNT {
            let at = 6 + 3 * self.owner[e];
            let (leg, base) = (e % LEG_COUNT, e < LEG_COUNT);
            let (point, nominal) = if base {
                (&mut x.base[leg], &n.base_points_m[leg])
            } else {
                (&mut x.platform[leg], &n.platform_points_m[leg])
            };
            for c in 0..3 {
                point[c] = shifted(nominal[c], t.attachment_point_m, &z[at + c]);
            }
        }
        for i in 0..LEG_COUNT {
            let l = shifted(n.leg_lengths_m[i], t.leg_length_m, &z[42 + i]);
            let k_nominal: Lanes = match self.laws[i] {
                LegLaw::Direct(k) => [k; LANES],
                LegLaw::Beam(ea) => l.map(|li| ea / li),
            };
            x.lengths[i] = l;
            x.stiffness[i] =
                std::array::from_fn(|c| k_nominal[c] * (1.0 + t.leg_stiffness_rel * z[i][c]));
        }
        x.mass = scaled(n.mass_kg, t.mass_rel, &z[48]);
        for k in 0..6 {
            x.inertia[k] = scaled(n.inertia_kg_m2[k], t.inertia_rel, &z[49 + k]);
        }
        for k in 0..3 {
            x.com[k] = shifted(n.center_of_mass_m[k], t.center_of_mass_m, &z[55 + k]);
        }
        let more = &z[DRAWS.min(z.len())..];
        for i in 0..LEG_COUNT {
            let (bending, joints, strut, preload) = if more.is_empty() {
                let one = [1.0; LANES];
                (one, one, one, [n.preload_n[i]; LANES])
            } else {
                (
                    shifted(1.0, t.bending_stiffness_rel, &more[i]),
                    shifted(1.0, t.joint_stiffness_rel, &more[6 + i]),
                    shifted(1.0, t.strut_mass_rel, &more[12 + i]),
                    shifted(n.preload_n[i], t.preload_n, &more[18 + i]),
                )
            };
            x.bending[i] = bending;
            x.joints[i] = joints;
            x.strut_mass_scale[i] = strut;
            x.preload[i] = preload;
        }
    }

    /// The first reason lane `l`'s parts are impossible, if any: per leg in order, a length or
    /// an axial stiffness that is not positive; per leg, a bending, joint or strut-mass factor
    /// that is negative (or NaN); then the mass; then the inertia.
    fn check(&self, x: &SampleLanes, l: usize) -> Result<(), SampleFailure> {
        for i in 0..LEG_COUNT {
            let (length_m, stiffness_n_per_m) = (x.lengths[i][l], x.stiffness[i][l]);
            if !is_positive(length_m) {
                return Err(SampleFailure::LegTooShort {
                    leg: i + 1,
                    length_m,
                });
            }
            if !is_positive(stiffness_n_per_m) {
                return Err(SampleFailure::NonPositiveStiffness {
                    leg: i + 1,
                    stiffness_n_per_m,
                });
            }
        }
        for i in 0..LEG_COUNT {
            let factors = [
                ("bending", x.bending[i][l]),
                ("joint", x.joints[i][l]),
                ("strut mass", x.strut_mass_scale[i][l]),
            ];
            if let Some(&(term, factor)) = factors.iter().find(|(_, f)| f.is_nan() || *f < 0.0) {
                return Err(SampleFailure::NegativeLegTerm {
                    leg: i + 1,
                    term,
                    factor,
                });
            }
        }
        let mass_kg = x.mass[l];
        if !is_positive(mass_kg) {
            return Err(SampleFailure::NonPositiveMass { mass_kg });
        }
        let inertia = x.inertia.map(|v| v[l]);
        if !inertia_admissible(&inertia) {
            // The fast check is conservative at round-off level; the full one decides and
            // explains.
            check_inertia(&symmetric3(&inertia)).map_err(SampleFailure::Inertia)?;
        }
        Ok(())
    }

    /// The rows of deviates a sample draws: [`DRAWS`], and [`LEG_TERM_DRAWS`] more when a
    /// leg-term tolerance is set.
    fn rows(&self) -> usize {
        if self.has_leg_terms() {
            DRAWS + LEG_TERM_DRAWS
        } else {
            DRAWS
        }
    }

    /// Whether any leg-term tolerance is set (and so [`LEG_TERM_DRAWS`] more are drawn).
    fn has_leg_terms(&self) -> bool {
        self.tolerances.leg_term_values().iter().any(|&t| t != 0.0)
    }
}

/// Whether `x > 0` (false for NaN).
fn is_positive(x: f64) -> bool {
    x > 0.0
}

/// Whether a symmetric 3x3 `[xx, yy, zz, xy, xz, yz]` is positive definite (LDLᵀ pivots).
fn positive_definite(a: &[f64; 6]) -> bool {
    let [xx, yy, zz, xy, xz, yz] = *a;
    let d1 = xx;
    if !is_positive(d1) {
        return false;
    }
    let (l21, l31) = (xy / d1, xz / d1);
    let d2 = yy - l21 * xy;
    if !is_positive(d2) {
        return false;
    }
    let l32 = (yz - l31 * xy) / d2;
    zz - l31 * xz - l32 * l32 * d2 > 0.0
}

/// The admissibility of [`crate::inertia::check_inertia`] without an eigen-solve: `I` positive
/// definite, and every principal moment at most `(1 + t) / (2 + t)` of the trace (the triangle
/// inequality `I_a ≤ (1 + t)(I_b + I_c)`, `t` = [`TRIANGLE_TOLERANCE`]), i.e. `c tr(I) 1 - I`
/// positive definite.
pub fn inertia_admissible(i: &[f64; 6]) -> bool {
    let c = (1.0 + TRIANGLE_TOLERANCE) / (2.0 + TRIANGLE_TOLERANCE) * (i[0] + i[1] + i[2]);
    positive_definite(i) && positive_definite(&[c - i[0], c - i[1], c - i[2], -i[3], -i[4], -i[5]])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fast::FastModel;

    fn sampler(t: Tolerances, seed: u64) -> Sampler {
        let model = Model::athena();
        let fast = FastModel::try_new(&model).unwrap();
        Sampler::new(&model, fast.nominal(), t, seed)
    }

    #[test]
    fn streams_depend_on_seed_and_index_only() {
        let s = sampler(Tolerances::default(), 3);
        assert_eq!(s.deviates(17), s.deviates(17));
        assert_ne!(s.deviates(17), s.deviates(18));
        assert_ne!(
            s.deviates(17),
            sampler(Tolerances::default(), 4).deviates(17)
        );
    }

    #[test]
    fn the_deviates_have_unit_variance() {
        for distribution in [Distribution::Normal, Distribution::Uniform] {
            let t = Tolerances {
                distribution,
                ..Default::default()
            };
            let s = sampler(t, 1);
            let (mut sum, mut sum2, mut n) = (0.0, 0.0, 0.0);
            for i in 0..2000 {
                for z in s.deviates(i) {
                    sum += z;
                    sum2 += z * z;
                    n += 1.0;
                }
            }
            let mean = sum / n;
            let var = sum2 / n - mean * mean;
            // 116000 deviates: the standard errors are about 0.003 and 0.004.
            assert!(mean.abs() < 0.015, "{distribution:?} mean {mean}");
            assert!((var - 1.0).abs() < 0.02, "{distribution:?} variance {var}");
        }
    }

    #[test]
    fn shared_platform_points_share_their_errors() {
        let t = Tolerances {
            attachment_point_m: 1e-3,
            ..Default::default()
        };
        let (s, ok) = sampler(t, 5).draw(0);
        assert_eq!(ok, Ok(()));
        // 6-3: legs 1-2, 3-4, 5-6 share a platform point; base points are all distinct.
        assert_eq!(s.platform_points_m[0], s.platform_points_m[1]);
        assert_eq!(s.platform_points_m[4], s.platform_points_m[5]);
        assert_ne!(s.platform_points_m[1], s.platform_points_m[2]);
        assert_ne!(s.base_points_m[0], s.base_points_m[1]);
    }

    #[test]
    fn the_fast_inertia_check_agrees_with_the_full_one() {
        let cases = [
            [5.62, 5.62, 11.25, 0.0, 0.0, 0.0],
            [5.0, 5.0, 11.0, 0.0, 0.0, 0.0],
            [1.0, 1.0, 1.0, 0.9, 0.0, 0.0],
            [1.0, 1.0, 1.0, 1.1, 0.0, 0.0],
            [2.0, 1.5, 1.8, 0.1, 0.0, -0.2],
            [1.0, -1.0, 1.0, 0.0, 0.0, 0.0],
        ];
        for c in cases {
            assert_eq!(
                inertia_admissible(&c),
                check_inertia(&symmetric3(&c)).is_ok(),
                "{c:?}"
            );
        }
    }

    /// The batched draw is the one-sample draw, lane by lane, with and without leg terms,
    /// for both distributions, and with impossible parts among them.
    #[test]
    fn a_batch_draws_what_each_sample_draws() {
        for distribution in [Distribution::Normal, Distribution::Uniform] {
            for leg_terms in [0.0, 0.1, 2.0] {
                let t = Tolerances {
                    leg_stiffness_rel: 0.05,
                    attachment_point_m: 1e-4,
                    leg_length_m: 1e-4,
                    mass_rel: 0.8,
                    inertia_rel: 0.05,
                    center_of_mass_m: 1e-3,
                    bending_stiffness_rel: leg_terms,
                    joint_stiffness_rel: leg_terms,
                    strut_mass_rel: leg_terms,
                    preload_n: 10.0 * leg_terms,
                    distribution,
                };
                let s = sampler(t, 11);
                let mut lanes = SampleLanes::splat(&s.nominal);
                let mut checks = std::array::from_fn(|_| Ok(()));
                let mut failures = 0;
                for first in (0..400).step_by(LANES) {
                    s.draw_lanes(first, &mut lanes, &mut checks);
                    for (l, got) in checks.iter().enumerate() {
                        let (one, check) = s.draw(first + l as u64);
                        // Impossible parts are replaced by the nominal ones.
                        let want = if check.is_ok() { one } else { s.nominal };
                        assert_eq!(
                            lanes.lane(l),
                            want,
                            "{distribution:?} sample {}",
                            first + l as u64
                        );
                        assert_eq!(*got, check);
                        failures += usize::from(check.is_err());
                    }
                }
                assert!(failures > 0, "{distribution:?}: no impossible part was met");
            }
        }
    }

    #[test]
    fn impossible_parts_are_reported() {
        let t = Tolerances {
            mass_rel: 2.0,
            ..Default::default()
        };
        let s = sampler(t, 2);
        let failed = (0..200)
            .filter_map(|i| s.draw(i).1.err())
            .collect::<Vec<_>>();
        // P(1 + 2 z <= 0) = P(z <= -0.5) = 31%.
        assert!((40..90).contains(&failed.len()), "{}", failed.len());
        assert!(
            failed
                .iter()
                .all(|f| matches!(f, SampleFailure::NonPositiveMass { .. }))
        );
    }
}
