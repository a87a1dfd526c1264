//! One shard of a study (`quell study --shard I/N`), and the digest that ties
//! a shard's part to its config.
//!
//! Exhaustive and random search run their rank slice ([`quell_search::shard`]),
//! so the N parts hold exactly the placements of one run, in its order; the
//! GA runs one island per shard, seeded `seed + I` (wrapping).

use quell_search::{shard, Ga, SearchError, Shard};
use serde::{Deserialize, Serialize};

use crate::config::{Config, SearchConfig};
use quell_search::Observer;

use crate::{Result, Study, StudyResults};

/// results.json's `shard`: which part of which study a part folder holds.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShardInfo {
    /// I, 0-based.
    pub index: usize,
    /// N, the number of shards.
    pub count: usize,
    /// [`config_digest`] of the study's config.
    pub config_digest: String,
}

/// A stable digest of a config: FNV-1a 64-bit of its JSON with object keys
/// sorted (serde_json's `Value` map), as 16 lowercase hex digits.
///
/// Not cryptographic: it tells parts of different configs apart, which is all
/// merging needs, without a hashing dependency.
pub fn config_digest(config: &Config) -> Result<String> {
    let text = serde_json::to_string(&serde_json::to_value(config)?)?;
    Ok(format!("{:016x}", fnv1a64(text.as_bytes())))
}

/// FNV-1a, 64 bits: h ← (h ⊕ byte) · 0x100000001b3 from 0xcbf29ce484222325.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325_u64, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

impl Study {
    /// Runs shard `shard` of the configured search; the results carry
    /// [`ShardInfo`] and `search.seed` is the seed this shard used.
    pub fn run_shard(
        &self,
        shard: Shard,
        observer: Option<&mut dyn Observer>,
    ) -> Result<StudyResults> {
        let space = self.space();
        let (mut results, seed) = match &self.config().search.strategy {
            SearchConfig::Exhaustive(_) => (
                self.run_with(&mut shard::exhaustive(space, shard)?, observer)?,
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
            // Adaptive strategies (greedy) cannot be split: their next ask depends on every cost.
            other => {
                let name = serde_json::to_value(other)?
                    .get("strategy")
                    .and_then(|v| v.as_str())
                    .unwrap_or("this")
                    .to_string();
                return Err(SearchError::Parameter {
                    field: "shard",
                    rule: "only exhaustive, random and ga searches split into shards",
                    value: name,
                }
                .into());
            }
        };
        results.search.seed = seed;
        results.shard = Some(ShardInfo {
            index: shard.index(),
            count: shard.count(),
            config_digest: config_digest(self.config())?,
        });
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
    fn digest_is_stable_and_tells_configs_apart() {
        let a = crate::config::parse(crate::PAPER_CONFIG).unwrap();
        let mut b = a.clone();
        b.control.dt *= 2.0;
        let d = config_digest(&a).unwrap();
        assert_eq!(d.len(), 16);
        assert_eq!(d, config_digest(&a.clone()).unwrap());
        assert_ne!(d, config_digest(&b).unwrap());
    }
}
