//! Deterministic work layout, per-sample seeds, shards, chunk results and their merge.
//!
//! **Layout.** The work of a sweep is the list of (case, ρ index, class, sample) in that nesting
//! order, cut into chunks of `chunk_size` consecutive samples of one (case, ρ, class). Chunk `i`
//! belongs to shard `s` of `N` iff `i mod N = s` (round robin, so every shard gets every ρ).
//!
//! **Seeds.** Sample `j` of (case c, ρ index r, class k) draws from
//! `ChaCha8Rng::seed_from_u64(mix(seed, c, r, code(k), j))` (SplitMix64 finaliser chain), so its
//! result depends neither on the chunk size, nor on the shard layout, nor on the number of threads.
//!
//! **Aggregates.** A chunk result holds only order-independent statistics (counts, sums of
//! integers, minima and maxima), so joining chunk results in any order — one run, or
//! `odsmc sweep merge` of any set of shards — gives bit-identical totals.

use super::sim::{Kind, Outcome, Status};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// File format tag of sweep results.
pub const FORMAT: &str = "odsmc-sweep/1";

/// SplitMix64 finaliser (S. Vigna, "An experimental exploration of Marsaglia's xorshift
/// generators, scrambled", ACM TOMS 42, 2016): a bijective 64-bit mix.
pub fn splitmix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A stable code per class (never reuse a number: it seeds the samples).
pub fn kind_code(k: Kind) -> u64 {
    match k {
        Kind::Random => 1,
        Kind::Sphere => 2,
        Kind::Lyapunov => 3,
        Kind::LtiRandom => 4,
        Kind::LtiWorst => 5,
        Kind::ParamMatched => 6,
        Kind::ParamUnmatched => 7,
    }
}

/// The seed of one sample.
pub fn sample_seed(seed: u64, case: usize, rho: usize, kind: Kind, sample: u64) -> u64 {
    let mut h = splitmix64(seed);
    for v in [case as u64, rho as u64, kind_code(kind), sample] {
        h = splitmix64(h ^ v);
    }
    h
}

/// FNV-1a 64-bit hash (hex), used to identify spec texts and configurations.
pub fn fnv1a_hex(bytes: &[u8]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in bytes {
        h ^= u64::from(*b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// One case of a sweep: a spec file (by content) and parameter values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CaseId {
    /// Display name, e.g. `pvtol[eps=0.5]`.
    pub name: String,
    /// FNV-1a hash of the spec file's text.
    pub spec_hash: String,
    /// Parameter values (family specs).
    pub params: BTreeMap<String, f64>,
}

/// Everything that determines the results of a sweep (its hash is the fingerprint).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Config {
    /// The cases.
    pub cases: Vec<CaseId>,
    /// ρ values.
    pub rho: Vec<f64>,
    /// Whether the ρ values are multiples of each case's ρ₁.
    pub relative: bool,
    /// Classes.
    pub kinds: Vec<Kind>,
    /// Samples per (case, ρ, class).
    pub samples: u64,
    /// Samples per chunk.
    pub chunk_size: u64,
    /// Seed.
    pub seed: u64,
    /// Horizon K.
    pub horizon: u64,
    /// Decay fraction ε.
    pub eps: f64,
}

impl Config {
    /// The fingerprint: FNV-1a of the format tag and the canonical JSON of the configuration.
    pub fn fingerprint(&self) -> String {
        let text = serde_json::to_string(self).unwrap_or_default();
        fnv1a_hex(format!("{FORMAT}\n{text}").as_bytes())
    }
    /// Chunks per (case, ρ, class).
    pub fn blocks(&self) -> u64 {
        self.samples.div_ceil(self.chunk_size.max(1))
    }
    /// Total number of chunks.
    pub fn total_chunks(&self) -> u64 {
        self.cases.len() as u64 * self.rho.len() as u64 * self.kinds.len() as u64 * self.blocks()
    }
    /// The chunk with a linear index.
    pub fn chunk(&self, index: u64) -> Chunk {
        let b = self.blocks();
        let nk = self.kinds.len() as u64;
        let nr = self.rho.len() as u64;
        let block = index % b;
        let rest = index / b;
        let kind = (rest % nk) as usize;
        let rest = rest / nk;
        let rho = (rest % nr) as usize;
        let case = (rest / nr) as usize;
        let first = block * self.chunk_size;
        let count = (self.samples - first).min(self.chunk_size);
        Chunk { index, case, rho, kind, first, count }
    }
}

/// A unit of work.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Chunk {
    /// Linear index.
    pub index: u64,
    /// Case index.
    pub case: usize,
    /// ρ index.
    pub rho: usize,
    /// Class index into `Config::kinds`.
    pub kind: usize,
    /// First sample index.
    pub first: u64,
    /// Number of samples.
    pub count: u64,
}

/// A shard `i/N` (0-based i).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// Index i, 0 ≤ i < N.
    pub index: u64,
    /// Count N ≥ 1.
    pub count: u64,
}

impl Shard {
    /// Parses `i/N`.
    ///
    /// # Errors
    /// A message for malformed input or i ≥ N.
    pub fn parse(s: &str) -> Result<Self, String> {
        let (a, b) = s.split_once('/').ok_or_else(|| format!("--shard must be i/N (e.g. 0/8), got \"{s}\""))?;
        let index: u64 = a.trim().parse().map_err(|_| format!("--shard: \"{a}\" is not a non-negative integer"))?;
        let count: u64 = b.trim().parse().map_err(|_| format!("--shard: \"{b}\" is not a positive integer"))?;
        if count == 0 || index >= count {
            return Err(format!(
                "--shard {s}: need 0 ≤ i < N (shards are numbered from 0, as Slurm array and Kubernetes Indexed Job indices)"
            ));
        }
        Ok(Self { index, count })
    }
    /// Whether a chunk belongs to this shard.
    pub fn owns(&self, chunk: u64) -> bool {
        chunk % self.count == self.index
    }
}

/// Order-independent statistics of a set of samples.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Stats {
    /// Samples.
    pub n: u64,
    /// Stable verdicts.
    pub stable: u64,
    /// Unstable verdicts.
    pub unstable: u64,
    /// Undecided verdicts.
    pub undecided: u64,
    /// Total steps simulated.
    pub steps: u64,
    /// Largest finite-time growth exponent ln(‖x(end)‖/‖x(0)‖)/steps.
    pub max_rate: Option<f64>,
    /// Smallest finite-time growth exponent.
    pub min_rate: Option<f64>,
    /// Smallest index of an unstable sample (to replay it).
    pub first_unstable: Option<u64>,
    /// Smallest index of an undecided sample.
    pub first_undecided: Option<u64>,
    /// Largest exact spectral radius (time-invariant classes).
    pub max_sr: Option<f64>,
    /// Time-invariant samples whose exact spectral radius exceeds 1 (unstable whatever the
    /// trajectory criterion says within the horizon).
    pub sr_unstable: u64,
    /// Time-invariant samples whose verdict contradicts the exact spectral radius (stable with
    /// ρ(A) > 1 or unstable with ρ(A) < 1).
    pub disagree: u64,
    /// Why the chunk was not simulated (no design, class not applicable).
    pub skipped: Option<String>,
}

fn omin(a: Option<f64>, b: Option<f64>) -> Option<f64> {
    match (a, b) {
        (Some(x), Some(y)) => Some(x.min(y)),
        (x, None) => x,
        (None, y) => y,
    }
}
fn omax(a: Option<f64>, b: Option<f64>) -> Option<f64> {
    match (a, b) {
        (Some(x), Some(y)) => Some(x.max(y)),
        (x, None) => x,
        (None, y) => y,
    }
}
fn ominu(a: Option<u64>, b: Option<u64>) -> Option<u64> {
    match (a, b) {
        (Some(x), Some(y)) => Some(x.min(y)),
        (x, None) => x,
        (None, y) => y,
    }
}

impl Stats {
    /// Adds one sample with index `j`.
    pub fn add(&mut self, j: u64, o: &Outcome) {
        self.n += 1;
        self.steps += o.steps;
        match o.status {
            Status::Stable => self.stable += 1,
            Status::Unstable => {
                self.unstable += 1;
                self.first_unstable = ominu(self.first_unstable, Some(j));
            }
            Status::Undecided => {
                self.undecided += 1;
                self.first_undecided = ominu(self.first_undecided, Some(j));
            }
        }
        let rate = o.log_growth / o.steps.max(1) as f64;
        if rate.is_finite() {
            self.max_rate = omax(self.max_rate, Some(rate));
            self.min_rate = omin(self.min_rate, Some(rate));
        }
        if let Some(sr) = o.exact_sr {
            self.max_sr = omax(self.max_sr, Some(sr));
            if sr > 1.0 {
                self.sr_unstable += 1;
            }
            if (o.status == Status::Stable && sr > 1.0) || (o.status == Status::Unstable && sr < 1.0) {
                self.disagree += 1;
            }
        }
    }
    /// Joins another set (commutative and associative).
    pub fn join(&mut self, o: &Stats) {
        self.n += o.n;
        self.stable += o.stable;
        self.unstable += o.unstable;
        self.undecided += o.undecided;
        self.steps += o.steps;
        self.max_rate = omax(self.max_rate, o.max_rate);
        self.min_rate = omin(self.min_rate, o.min_rate);
        self.first_unstable = ominu(self.first_unstable, o.first_unstable);
        self.first_undecided = ominu(self.first_undecided, o.first_undecided);
        self.max_sr = omax(self.max_sr, o.max_sr);
        self.disagree += o.disagree;
        self.sr_unstable += o.sr_unstable;
        if self.skipped.is_none() {
            self.skipped.clone_from(&o.skipped);
        }
    }
    /// stable / n (NaN for n = 0).
    pub fn fraction_stable(&self) -> f64 {
        self.stable as f64 / self.n as f64
    }
}

/// The result of one chunk.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ChunkResult {
    /// Linear chunk index.
    pub index: u64,
    /// Statistics of its samples.
    pub stats: Stats,
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cfg(samples: u64, chunk: u64) -> Config {
        Config {
            cases: vec![CaseId { name: "a".into(), spec_hash: "0".into(), params: BTreeMap::new() }; 2],
            rho: vec![0.1, 0.2, 0.3],
            relative: true,
            kinds: vec![Kind::Random, Kind::LtiWorst],
            samples,
            chunk_size: chunk,
            seed: 7,
            horizon: 10,
            eps: 1e-6,
        }
    }

    #[test]
    fn layout_covers_every_sample_once() {
        for (samples, chunk) in [(10, 3), (10, 10), (10, 25), (1, 1)] {
            let c = cfg(samples, chunk);
            let mut seen = std::collections::BTreeSet::new();
            for i in 0..c.total_chunks() {
                let ch = c.chunk(i);
                for j in ch.first..ch.first + ch.count {
                    assert!(seen.insert((ch.case, ch.rho, ch.kind, j)), "duplicate at chunk {i}");
                }
            }
            assert_eq!(seen.len() as u64, 2 * 3 * 2 * samples);
        }
    }

    #[test]
    fn shards_partition_the_chunks() {
        let c = cfg(10, 3);
        for n in 1..6 {
            for i in 0..c.total_chunks() {
                let owners = (0..n).filter(|s| Shard { index: *s, count: n }.owns(i)).count();
                assert_eq!(owners, 1);
            }
        }
        assert!(Shard::parse("3/3").is_err() && Shard::parse("a/3").is_err() && Shard::parse("0/0").is_err());
        assert_eq!(Shard::parse("2/5").unwrap(), Shard { index: 2, count: 5 });
    }

    #[test]
    fn seeds_differ_across_coordinates_and_hash_is_fnv() {
        let s = sample_seed(1, 0, 0, Kind::Random, 0);
        assert_ne!(s, sample_seed(1, 0, 0, Kind::Random, 1));
        assert_ne!(s, sample_seed(1, 0, 0, Kind::Sphere, 0));
        assert_ne!(s, sample_seed(1, 0, 1, Kind::Random, 0));
        assert_ne!(s, sample_seed(1, 1, 0, Kind::Random, 0));
        assert_ne!(s, sample_seed(2, 0, 0, Kind::Random, 0));
        // Published FNV-1a 64 test vectors: "" → cbf29ce484222325, "a" → af63dc4c8601ec8c.
        assert_eq!(fnv1a_hex(b""), "cbf29ce484222325");
        assert_eq!(fnv1a_hex(b"a"), "af63dc4c8601ec8c");
    }

    #[test]
    fn join_is_order_independent() {
        let mk = |j: u64, st: Status, g: f64, sr: Option<f64>| {
            let mut s = Stats::default();
            s.add(j, &Outcome { status: st, steps: 10, log_growth: g, exact_sr: sr });
            s
        };
        let parts = [
            mk(3, Status::Stable, -20.0, Some(0.9)),
            mk(1, Status::Unstable, 15.0, Some(1.2)),
            mk(2, Status::Undecided, -1.0, None),
            mk(0, Status::Stable, -14.0, Some(1.01)),
        ];
        let mut fwd = Stats::default();
        parts.iter().for_each(|p| fwd.join(p));
        let mut rev = Stats::default();
        parts.iter().rev().for_each(|p| rev.join(p));
        assert_eq!(fwd, rev);
        assert_eq!((fwd.stable, fwd.unstable, fwd.undecided, fwd.disagree), (2, 1, 1, 1));
        assert_eq!((fwd.first_unstable, fwd.max_sr), (Some(1), Some(1.2)));
    }
}
