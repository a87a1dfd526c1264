//! One shard of a study (`quell study --shard I/N`), and the digests that
//! tie a shard's part to its config, to the files the config read, and to
//! its own entries.
//!
//! Exhaustive and random search run their rank slice ([`quell_search::shard`]),
//! so the N parts hold exactly the placements of one run, in its order; the
//! GA runs one island per shard, seeded `seed + I` (wrapping).

use std::path::{Path, PathBuf};

use quell_search::{shard, Ga, SearchError, Shard};
use serde::{Deserialize, Serialize};

use crate::config::{Config, SearchConfig};
use quell_search::Observer;

use crate::{ConfigError, Result, Study, StudyResults};

/// results.json's `shard`: which part of which study a part folder holds,
/// and what it read.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShardInfo {
    /// I, 0-based.
    pub index: usize,
    /// N, the number of shards.
    pub count: usize,
    /// [`config_digest`] of the study's config and of the files it read.
    pub config_digest: String,
    /// The folder the config's file names were resolved against, absolute
    /// (`quell merge` resolves them against it again).
    pub folder: PathBuf,
    /// Every file the config reads ([`Config::input_files`]), as resolved,
    /// with the digest of its contents.
    pub inputs: Vec<InputDigest>,
    /// [`results_digest`] of the part.
    pub results_digest: String,
}

/// A file a shard's study read.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InputDigest {
    /// The config field naming it, e.g. `plant.fe_model.mass`.
    pub field: String,
    /// Its path: the field's file name resolved against [`ShardInfo::folder`].
    pub path: PathBuf,
    /// FNV-1a 64-bit of its bytes, 16 lowercase hex digits.
    pub digest: String,
}

/// FNV-1a, 64 bits: h ← (h ⊕ byte) · 0x100000001b3 from 0xcbf29ce484222325.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h = Fnv(FNV_OFFSET);
    h.update(bytes);
    h.0
}

const FNV_OFFSET: u64 = 0xcbf2_9ce4_8422_2325;

/// FNV-1a over a stream, so that a part's results are hashed as they are
/// serialised, without their text in memory.
struct Fnv(u64);

impl Fnv {
    fn update(&mut self, bytes: &[u8]) {
        self.0 = bytes.iter().fold(self.0, |h, &b| {
            (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
        });
    }
}

impl std::io::Write for Fnv {
    fn write(&mut self, bytes: &[u8]) -> std::io::Result<usize> {
        self.update(bytes);
        Ok(bytes.len())
    }

    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

fn hex(h: u64) -> String {
    format!("{h:016x}")
}

/// The files `config` reads, resolved against `folder`, with the digests of
/// their contents; an unreadable one is an error naming its field and path.
pub fn input_digests(
    config: &Config,
    folder: &Path,
) -> std::result::Result<Vec<InputDigest>, ConfigError> {
    config
        .input_files()
        .into_iter()
        .map(|f| {
            let path = folder.join(&f.name);
            let bytes = std::fs::read(&path).map_err(|e| {
                ConfigError::new(&f.field, format!("cannot read {}: {e}", path.display()))
            })?;
            Ok(InputDigest {
                field: f.field,
                digest: hex(fnv1a64(&bytes)),
                path,
            })
        })
        .collect()
}

/// A stable digest of a config and the files it reads: FNV-1a 64-bit of its
/// JSON with object keys sorted (serde_json's `Value` map), followed by a
/// line `\n<field> <digest>` per input file, as 16 lowercase hex digits.
///
/// Not cryptographic: it tells parts of different configs (or of different
/// matrices behind the same file names) apart, which is all merging needs,
/// without a hashing dependency.
pub fn config_digest(config: &Config, inputs: &[InputDigest]) -> Result<String> {
    let mut h = Fnv(FNV_OFFSET);
    serde_json::to_writer(&mut h, &serde_json::to_value(config)?)?;
    for input in inputs {
        h.update(format!("\n{} {}", input.field, input.digest).as_bytes());
    }
    Ok(hex(h.0))
}

/// [`ShardInfo::results_digest`]: FNV-1a 64-bit of `results` as compact JSON
/// (results.json's fields in their schema order) with `shard.results_digest`
/// empty, which is put back as it was. It covers every entry, count, the
/// best and the rest of `shard`, so a part edited by hand no longer matches.
pub fn results_digest(results: &mut StudyResults) -> Result<String> {
    let own = results
        .shard
        .as_mut()
        .map(|s| std::mem::take(&mut s.results_digest));
    let mut h = Fnv(FNV_OFFSET);
    let written = serde_json::to_writer(&mut h, &*results);
    if let (Some(s), Some(own)) = (results.shard.as_mut(), own) {
        s.results_digest = own;
    }
    written?;
    Ok(hex(h.0))
}

/// Checks a part against itself: its shard exists, its config and input
/// digests give its `config_digest`, and its entries its `results_digest`.
/// `Err` says why it is damaged; `Ok` also for results without `shard`.
pub fn check_part(results: &mut StudyResults) -> std::result::Result<(), String> {
    let Some(info) = &results.shard else {
        return Ok(());
    };
    if info.index >= info.count {
        return Err(format!(
            "shard.index {} is not below shard.count {} (shard {} of {} does not exist)",
            info.index, info.count, info.index, info.count
        ));
    }
    let reads: Vec<String> = results
        .config
        .input_files()
        .into_iter()
        .map(|f| f.field)
        .collect();
    let listed: Vec<&String> = info.inputs.iter().map(|i| &i.field).collect();
    if listed != reads.iter().collect::<Vec<_>>() {
        return Err(format!(
            "shard.inputs lists {listed:?}, but its config reads {reads:?}"
        ));
    }
    let own = config_digest(&results.config, &info.inputs).map_err(|e| e.to_string())?;
    if own != info.config_digest {
        return Err(format!(
            "its config's digest is {own}, its shard.config_digest {}",
            info.config_digest
        ));
    }
    let claimed = info.results_digest.clone();
    let own = results_digest(results).map_err(|e| e.to_string())?;
    if own != claimed {
        return Err(format!(
            "its entries' digest is {own}, its shard.results_digest {claimed} (edited since the shard wrote it?)"
        ));
    }
    Ok(())
}

impl ShardInfo {
    /// Checks that the files the shard's study read are still in
    /// [`ShardInfo::folder`], unchanged; `Err` names the field and the file.
    pub fn check_inputs(&self, config: &Config) -> std::result::Result<(), String> {
        let now = input_digests(config, &self.folder).map_err(|e| e.to_string())?;
        for (then, now) in self.inputs.iter().zip(&now) {
            if then.digest != now.digest {
                return Err(format!(
                    "{}: {} has changed since the shard read it (digest {}, then {})",
                    now.field,
                    now.path.display(),
                    now.digest,
                    then.digest
                ));
            }
        }
        Ok(())
    }
}

impl Study {
    /// Runs shard `shard` of the configured search; the results carry
    /// [`ShardInfo`] and `search.seed` is the seed this shard used.
    pub fn run_shard(
        &self,
        shard: Shard,
        observer: Option<&mut dyn Observer>,
    ) -> Result<StudyResults> {
        // The inputs as they are now, before the search: the study has just read them.
        let folder = std::fs::canonicalize(self.base()).map_err(|e| {
            ConfigError::new(
                ".",
                format!(
                    "cannot resolve the config's folder {}: {e}",
                    self.base().display()
                ),
            )
        })?;
        let inputs = input_digests(self.config(), &folder)?;
        let space = self.space();
        let (mut results, seed) = match &self.config().search.strategy {
            SearchConfig::Exhaustive(_) => (
                self.run_exhaustive(&mut shard::exhaustive(space, shard)?, observer)?,
                None,
            ),
            SearchConfig::Random(p) => (
                self.run_with(&mut shard::random(space, *p, shard)?, observer)?,
                Some(p.seed),
            ),
            SearchConfig::Ga(p) => {
                let mut island = self.ga_params(p);
                island.seed = p.seed.wrapping_add(shard.index() as u64);
                (
                    self.run_with(&mut Ga::new(island)?, observer)?,
                    Some(island.seed),
                )
            }
            // Each shard proves the optimum of its range of ranks.
            SearchConfig::BranchAndBound(_) => {
                let total = space.size().ok_or(SearchError::Parameter {
                    field: "shard",
                    rule: "branch and bound in shards needs C(n, k) < 2¹²⁸",
                    value: format!("C({}, {})", space.candidates(), space.count()),
                })?;
                (
                    self.run_branch_and_bound(Some(shard.range(total)), observer)?,
                    None,
                )
            }
            // Adaptive strategies (greedy) cannot be split: their next ask depends on every cost.
            SearchConfig::Greedy(_) => return Err(SearchError::Parameter {
                field: "shard",
                rule: "only exhaustive, random, ga and branch_and_bound searches split into shards",
                value: "greedy".to_string(),
            }
            .into()),
        };
        results.search.seed = seed;
        results.shard = Some(ShardInfo {
            index: shard.index(),
            count: shard.count(),
            config_digest: config_digest(self.config(), &inputs)?,
            folder,
            inputs,
            results_digest: String::new(),
        });
        let digest = results_digest(&mut results)?;
        if let Some(s) = results.shard.as_mut() {
            s.results_digest = digest;
        }
        Ok(results)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv1a64_matches_the_published_vectors() {
        // From the FNV reference (Noll): "" and "a", "foobar".
        assert_eq!(fnv1a64(b""), 0xcbf29ce484222325);
        assert_eq!(fnv1a64(b"a"), 0xaf63dc4c8601ec8c);
        assert_eq!(fnv1a64(b"foobar"), 0x85944171f73967e8);
    }

    #[test]
    fn digest_is_stable_and_tells_configs_and_inputs_apart() {
        let a = crate::config::parse(crate::PAPER_CONFIG).unwrap();
        let mut b = a.clone();
        b.control.dt *= 2.0;
        let d = config_digest(&a, &[]).unwrap();
        assert_eq!(d.len(), 16);
        assert_eq!(d, config_digest(&a.clone(), &[]).unwrap());
        assert_ne!(d, config_digest(&b, &[]).unwrap());
        let input = |digest: &str| InputDigest {
            field: "plant.fe_model.mass".into(),
            path: "M.mtx".into(),
            digest: digest.into(),
        };
        let one = config_digest(&a, &[input("0000000000000001")]).unwrap();
        assert_ne!(one, d);
        assert_ne!(
            one,
            config_digest(&a, &[input("0000000000000002")]).unwrap()
        );
    }
}
