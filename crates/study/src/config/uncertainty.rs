//! `uncertainty` and `robust`: the schema of a robust study, the seeded
//! draws (common random numbers: one list of samples for every placement)
//! and the sampled plants built from them by the plant crate.
//!
//! Draws, from ChaCha8 seeded with `seed`, sample by sample: for a modal
//! model every kept mode's frequency scale 1 + σ_f·N(0, 1), every mode's
//! damping ratio uniform in `damping_ratio_range` (the nominal ζ without
//! it), every location's gain scale 1 + σ_g·N(0, 1); for a chain every
//! mass's, then every element's stiffness and damping scale (a
//! second-order plant: per DOF). N(0, 1) by Box–Muller from two uniforms.

use quell_design::RobustStatistic;
use quell_linalg::StateSpace;
use quell_plant::Chain;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::de::{Deserializer, MapAccess, Visitor};
use serde::{Deserialize, Serialize};

use crate::model::Model;
use crate::ConfigError;

/// Most samples a robust study takes.
pub const MAX_SAMPLES: usize = 10_000;

/// `uncertainty`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UncertaintyConfig {
    /// How many sampled plants.
    pub samples: usize,
    /// The draws' seed.
    pub seed: u64,
    /// σ of every kept mode's relative frequency (modal models).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub natural_frequency_std: Option<f64>,
    /// [lo, hi]: every kept mode's damping ratio, uniform (modal models).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damping_ratio_range: Option<[f64; 2]>,
    /// σ of every location's relative actuator gain (modal models).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub actuator_gain_std: Option<f64>,
    /// σ of every mass (chains; second-order plants: per DOF).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass_std: Option<f64>,
    /// σ of every element's stiffness (chains; second-order plants: per DOF).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stiffness_std: Option<f64>,
    /// σ of every element's damping (chains; second-order plants: per DOF).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damping_std: Option<f64>,
}

/// `robust`: `"mean"`, `"worst"` or `{"quantile": q}`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RobustConfig {
    /// The mean J over the stable samples.
    Mean,
    /// The worst J.
    Worst,
    /// The q-quantile.
    Quantile(f64),
}

impl From<RobustConfig> for RobustStatistic {
    fn from(r: RobustConfig) -> Self {
        match r {
            RobustConfig::Mean => Self::Mean,
            RobustConfig::Worst => Self::Worst,
            RobustConfig::Quantile(q) => Self::Quantile(q),
        }
    }
}

impl Serialize for RobustConfig {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        match self {
            Self::Mean => serializer.serialize_str("mean"),
            Self::Worst => serializer.serialize_str("worst"),
            Self::Quantile(q) => {
                let mut m = serializer.serialize_map(Some(1))?;
                m.serialize_entry("quantile", q)?;
                m.end()
            }
        }
    }
}

impl<'de> Deserialize<'de> for RobustConfig {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = RobustConfig;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("\"mean\", \"worst\" or {\"quantile\": q}")
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<RobustConfig, E> {
                match v {
                    "mean" => Ok(RobustConfig::Mean),
                    "worst" => Ok(RobustConfig::Worst),
                    other => Err(E::invalid_value(serde::de::Unexpected::Str(other), &self)),
                }
            }
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<RobustConfig, A::Error> {
                #[derive(Deserialize)]
                #[serde(deny_unknown_fields)]
                struct Q {
                    quantile: f64,
                }
                Q::deserialize(serde::de::value::MapAccessDeserializer::new(map))
                    .map(|q| RobustConfig::Quantile(q.quantile))
            }
        }
        deserializer.deserialize_any(V)
    }
}

/// One sample, as results.json records it (`uncertainty.drawn[i]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Drawn {
    /// A modal model's sample.
    Modal {
        /// ωᵢ's factor, one per kept mode.
        frequency_scale: Vec<f64>,
        /// ζᵢ, one per kept mode.
        damping_ratio: Vec<f64>,
        /// Location ℓ's modal input factor, one per location.
        actuator_gain_scale: Vec<f64>,
    },
    /// A chain's (or a second-order plant's) sample.
    Physical {
        /// One per mass (DOF).
        mass_scale: Vec<f64>,
        /// One per element (DOF).
        stiffness_scale: Vec<f64>,
        /// One per element (DOF).
        damping_scale: Vec<f64>,
    },
}

/// The draws and their plants (continuous, every location).
pub(super) struct Sampled {
    pub(super) drawn: Vec<Drawn>,
    pub(super) plants: Vec<StateSpace>,
}

/// Draws `u`'s samples for `model` (a chain's when `chain`) and builds their
/// plants; every rule under its JSON path.
pub(super) fn sample(
    u: &UncertaintyConfig,
    chain: Option<&Chain>,
    model: &Model,
) -> Result<Sampled, ConfigError> {
    const P: &str = "uncertainty";
    if u.samples == 0 || u.samples > MAX_SAMPLES {
        return Err(ConfigError::new(
            "uncertainty.samples",
            format!("must be in 1 … {MAX_SAMPLES}, got {}", u.samples),
        ));
    }
    let modal_fields = [
        ("natural_frequency_std", u.natural_frequency_std),
        ("actuator_gain_std", u.actuator_gain_std),
    ];
    let physical_fields = [
        ("mass_std", u.mass_std),
        ("stiffness_std", u.stiffness_std),
        ("damping_std", u.damping_std),
    ];
    for (name, v) in modal_fields.iter().chain(&physical_fields) {
        if let Some(s) = v {
            if !(s.is_finite() && *s >= 0.0) {
                return Err(ConfigError::new(
                    format!("{P}.{name}"),
                    format!("must be finite and ≥ 0, got {s}"),
                ));
            }
        }
    }
    let modal = model.modal;
    let wrong = |name: &str, what: &str| {
        ConfigError::new(
            format!("{P}.{name}"),
            format!(
                "is for {what}; this plant is {}",
                if modal {
                    "a modal model"
                } else {
                    "a physical model"
                }
            ),
        )
    };
    if modal {
        if let Some((name, _)) = physical_fields.iter().find(|(_, v)| v.is_some()) {
            return Err(wrong(name, "chains and second_order plants"));
        }
    } else {
        if let Some((name, _)) = modal_fields.iter().find(|(_, v)| v.is_some()) {
            return Err(wrong(name, "modal models (beams, reduced fe_models)"));
        }
        if u.damping_ratio_range.is_some() {
            return Err(wrong(
                "damping_ratio_range",
                "modal models (beams, reduced fe_models)",
            ));
        }
    }
    if let Some([lo, hi]) = u.damping_ratio_range {
        if !(lo.is_finite() && hi.is_finite() && lo >= 0.0 && hi < 1.0) {
            return Err(ConfigError::new(
                format!("{P}.damping_ratio_range"),
                format!("must be damping ratios in [0, 1), got [{lo}, {hi}]"),
            ));
        }
        if lo > hi {
            return Err(ConfigError::new(
                format!("{P}.damping_ratio_range"),
                format!("is empty: [{lo}, {hi}] (lo > hi)"),
            ));
        }
    }
    let mut rng = ChaCha8Rng::seed_from_u64(u.seed);
    let all: Vec<usize> = (1..=model.system.locations()).collect();
    let mut drawn = Vec::with_capacity(u.samples);
    let mut plants = Vec::with_capacity(u.samples);
    for s in 0..u.samples {
        let scales = |rng: &mut ChaCha8Rng,
                      name: &'static str,
                      sigma: Option<f64>,
                      count: usize| {
            (0..count)
                .map(|_| {
                    let v = 1.0 + sigma.unwrap_or(0.0) * normal(rng);
                    if v > 0.0 {
                        Ok(v)
                    } else {
                        Err(ConfigError::new(
                            format!("{P}.{name}"),
                            format!("sample {s} drew a scale {v} ≤ 0: σ is too large for a relative perturbation"),
                        ))
                    }
                })
                .collect::<Result<Vec<f64>, ConfigError>>()
        };
        let (d, system) = if modal {
            let r = model.coordinates();
            let frequency_scale = scales(
                &mut rng,
                "natural_frequency_std",
                u.natural_frequency_std,
                r,
            )?;
            let damping_ratio = match u.damping_ratio_range {
                Some([lo, hi]) => (0..r)
                    .map(|_| lo + (hi - lo) * rng.random::<f64>())
                    .collect(),
                None => model.modal_damping_ratios().unwrap_or_default(),
            };
            let gain = scales(
                &mut rng,
                "actuator_gain_std",
                u.actuator_gain_std,
                all.len(),
            )?;
            let system = model.modal_sample(&frequency_scale, &damping_ratio, &gain);
            (
                Drawn::Modal {
                    frequency_scale,
                    damping_ratio,
                    actuator_gain_scale: gain,
                },
                system,
            )
        } else {
            let (nm, ne) = match chain {
                Some(c) => (c.masses.len(), c.stiffness.len()),
                None => (model.coordinates(), model.coordinates()),
            };
            let mass_scale = scales(&mut rng, "mass_std", u.mass_std, nm)?;
            let stiffness_scale = scales(&mut rng, "stiffness_std", u.stiffness_std, ne)?;
            let damping_scale = scales(&mut rng, "damping_std", u.damping_std, ne)?;
            let system = match chain {
                Some(c) => c
                    .scaled(&mass_scale, &stiffness_scale, &damping_scale)
                    .and_then(|c| c.build()),
                None => model.physical_sample(&mass_scale, &stiffness_scale, &damping_scale),
            };
            (
                Drawn::Physical {
                    mass_scale,
                    stiffness_scale,
                    damping_scale,
                },
                system,
            )
        };
        let plant = system
            .and_then(|sys| sys.state_space(&all))
            .map_err(|e| ConfigError::new(P, format!("sample {s}: {e}")))?;
        drawn.push(d);
        plants.push(plant);
    }
    Ok(Sampled { drawn, plants })
}

/// N(0, 1) by Box–Muller (one of the pair), from two uniforms in (0, 1].
fn normal(rng: &mut ChaCha8Rng) -> f64 {
    let u1 = 1.0 - rng.random::<f64>();
    let u2 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
}
