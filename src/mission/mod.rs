//! Missions: the file format, `--set` overrides and validation, resolved into a [`Mission`].
//!
//! A mission file is TOML (docs/mission-format.md documents every key, unit and default).
//! Loading goes in three steps, each of which can only fail with an [`InputError`] that names
//! the origin (file or `--set`), the key, the value and the rule:
//! 1. parse the text into a TOML table and apply the `--set section.key=VALUE` overrides;
//! 2. read every key with its type and range (`reader`), rejecting unknown keys;
//! 3. check that the mission can be feasible at all (`feasibility`).
//!
//! Units: powers in mW (dBm in the `[link]` keys, converted once here), lengths in the
//! paper's normalised length unit, time in seconds. `beta_bar = gamma0 * N0`.

pub(crate) mod feasibility;
mod method;
mod reader;

pub use method::Method;

use crate::error::InputError;
use crate::link::{EveDisc, EveDiscs, Harvester, LinkModel, Logistic, RateModel};
use crate::named::display_by_name;
use clap::ValueEnum;
use serde::{Deserialize, Serialize};
use std::path::Path;

use crate::geom::{vec2_serde, Vec2};

/// The paper's mission, embedded so that every command works without a file.
pub const PAPER_MISSION_TOML: &str = include_str!("../../missions/paper.toml");
/// The origin name used in messages about the embedded mission.
pub(crate) const EMBEDDED_ORIGIN: &str = "<embedded paper mission>";

/// Largest number of slots a mission may ask for (memory and solve time grow with it).
pub const MAX_SLOTS: usize = 10_000;

/// A resolved, validated mission. Construct it with [`Mission::load`], [`Mission::from_toml_str`]
/// or [`Mission::paper`]; every value in it has passed the rules of docs/mission-format.md.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Mission {
    pub name: String,
    pub time: Time,
    pub geometry: Geometry,
    pub source: Uav,
    pub jammer: Uav,
    pub link: LinkConfig,
    pub channel: ChannelConfig,
    pub planner: PlannerConfig,
    pub simulation: SimulationConfig,
    /// The eavesdroppers given as an `[[eavesdropper]]` array (several discs); empty when the
    /// one eavesdropper is `geometry.eve_estimate` / `eve_radius`.
    #[serde(
        default,
        rename = "eavesdropper",
        skip_serializing_if = "Vec::is_empty"
    )]
    pub eavesdroppers: Vec<EavesdropperConfig>,
}

/// One entry of the `[[eavesdropper]]` array: the centre and radius of its uncertainty disc.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EavesdropperConfig {
    /// Centre w_E_hat of its uncertainty disc.
    #[serde(with = "vec2_serde")]
    pub estimate: Vec2,
    /// Radius R_E of its disc.
    pub radius: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Time {
    /// Mission time T in seconds.
    pub duration_s: f64,
    /// Number of slots N.
    pub slots: usize,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Geometry {
    /// Flying altitude H of both UAVs.
    pub altitude: f64,
    /// Radius R_tilde of the permitted flying zone, centred at the destination.
    pub zone_radius: f64,
    /// Destination D's horizontal position w_D (altitude 0).
    #[serde(with = "vec2_serde")]
    pub destination: Vec2,
    /// Centre w_E_hat of the one eavesdropper's uncertainty disc (absent where the mission
    /// has an `[[eavesdropper]]` array).
    #[serde(
        default,
        with = "crate::geom::vec2_option_serde",
        skip_serializing_if = "Option::is_none"
    )]
    pub eve_estimate: Option<Vec2>,
    /// Radius R_E of that disc.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub eve_radius: Option<f64>,
    /// Safety distance D_tilde between the UAVs.
    pub safety_distance: f64,
    /// Maximum horizontal speed V_max, in length units per second.
    pub max_speed: f64,
}

/// One UAV's launch and landing sites and power limits.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Uav {
    #[serde(with = "vec2_serde")]
    pub start: Vec2,
    #[serde(with = "vec2_serde")]
    pub end: Vec2,
    /// Average power per slot P_bar (mW); the budget is N * P_bar.
    pub average_power_mw: f64,
    /// Peak power per slot P_hat (mW).
    pub peak_power_mw: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LinkConfig {
    /// Receiver noise power N0 (dBm), the same at D and E.
    pub noise_dbm: f64,
    /// Reference SNR gamma0 = beta_bar / N0 (dB).
    pub(crate) gamma0_db: f64,
    /// Path-loss exponent alpha.
    pub path_loss_exponent: f64,
    /// Energy-harvesting threshold Psi_H (dBm).
    pub eh_threshold_dbm: f64,
    /// Energy-conversion efficiency eta of the linear harvester (absent for the logistic).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub eh_efficiency: Option<f64>,
    /// The harvester's model; the linear one is not written out, so files of missions with it
    /// stay as they were.
    #[serde(default, skip_serializing_if = "HarvesterKind::is_linear")]
    pub harvester: HarvesterKind,
    /// The logistic's saturation M (mW).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub logistic_max_mw: Option<f64>,
    /// The logistic's steepness a (1/mW).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub logistic_steepness_per_mw: Option<f64>,
    /// The logistic's midpoint b (mW).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub logistic_midpoint_mw: Option<f64>,
}

/// The harvester's model (docs/model.md, "The harvester").
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize, ValueEnum)]
#[serde(rename_all = "kebab-case")]
#[value(rename_all = "kebab-case")]
pub enum HarvesterKind {
    /// `E_H = eta (1 - zeta) C`, the paper's model.
    #[default]
    Linear,
    /// The logistic of Boshkovska et al. (2015), saturating at `logistic_max_mw`.
    Logistic,
}

impl HarvesterKind {
    fn is_linear(&self) -> bool {
        *self == HarvesterKind::Linear
    }
}

impl LinkConfig {
    /// The harvester these keys describe (the reader has checked that they describe one).
    pub fn harvester(&self) -> Harvester {
        let given = |v: Option<f64>, key: &str| {
            v.unwrap_or_else(|| panic!("a validated {:?} harvester has link.{key}", self.harvester))
        };
        match self.harvester {
            HarvesterKind::Linear => Harvester::Linear {
                efficiency: given(self.eh_efficiency, "eh_efficiency"),
            },
            HarvesterKind::Logistic => Harvester::Logistic(Logistic {
                max_mw: given(self.logistic_max_mw, "logistic_max_mw"),
                steepness_per_mw: given(
                    self.logistic_steepness_per_mw,
                    "logistic_steepness_per_mw",
                ),
                midpoint_mw: given(self.logistic_midpoint_mw, "logistic_midpoint_mw"),
            }),
        }
    }
}

/// Propagation environment presets of Al-Hourani et al. for the probabilistic LoS model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, ValueEnum)]
#[serde(rename_all = "kebab-case")]
#[value(rename_all = "kebab-case")]
pub enum Environment {
    Suburban,
    Urban,
    DenseUrban,
    HighRise,
    Custom,
}

display_by_name!(Environment, SmallScale, HarvesterKind);

impl Environment {
    /// The preset's `(a, b)` of `P_LoS = 1 / (1 + a exp(-b (theta - a)))`, theta in degrees
    /// (docs/model.md, section 7).
    pub(crate) fn los_parameters(self) -> Option<(f64, f64)> {
        match self {
            Environment::Suburban => Some((4.88, 0.43)),
            Environment::Urban => Some((9.61, 0.16)),
            Environment::DenseUrban => Some((12.08, 0.11)),
            Environment::HighRise => Some((27.23, 0.08)),
            Environment::Custom => None,
        }
    }
}

/// Small-scale fading model of the simulator.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, ValueEnum)]
#[serde(rename_all = "kebab-case")]
#[value(rename_all = "kebab-case")]
pub enum SmallScale {
    /// No small-scale fading: |g|^2 = 1.
    None,
    /// Rician with factor K on LoS links, Rayleigh on NLoS links.
    Rician,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ChannelConfig {
    pub environment: Environment,
    pub los_a: f64,
    pub los_b: f64,
    /// NLoS excess loss kappa, in dB (kappa = 10^(-nlos_excess_db/10)).
    pub nlos_excess_db: f64,
    /// Rician factor K of LoS links, in dB.
    pub rician_k_db: f64,
    pub small_scale: SmallScale,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlannerConfig {
    pub method: Method,
    /// Stop when the objective the planner maximises rises by less than this over an iteration
    /// (bits/s/Hz); for the paper method (Algorithm 1) the smooth objective. `eh-aware` uses its
    /// own rule (true ASR gain below 1e-6) and `min(max_iterations, 30)` per start.
    pub tolerance: f64,
    pub max_iterations: usize,
    /// Outage targets (docs/outage.md): absent means nominal planning for the mean channel.
    #[serde(flatten)]
    pub targets: OutageTargets,
}

/// The outage targets of an outage-constrained plan, probabilities in (0, 1); each absent
/// target leaves its outage unconstrained (all absent: nominal planning).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct OutageTargets {
    /// Connection outage: the share of transmitting slots that D cannot decode.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub connection_outage_max: Option<f64>,
    /// Secrecy outage at the worst eavesdropper of the disc: the share of transmitting slots
    /// whose secret leaks.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub secrecy_outage_max: Option<f64>,
    /// EH outage: the share of all slots below Psi_H.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub eh_outage_max: Option<f64>,
    /// The planner plans each predicted outage at `(1 - margin)` times its target, so that a
    /// Monte Carlo of thousands of runs confirms the target at the 95% upper bound of its
    /// measured share (docs/outage.md). Used only with a target.
    #[serde(
        default = "default_outage_margin",
        skip_serializing_if = "is_default_outage_margin"
    )]
    pub(crate) outage_margin: f64,
}

/// The default [`OutageTargets::outage_margin`].
pub(crate) const DEFAULT_OUTAGE_MARGIN: f64 = 0.05;

fn default_outage_margin() -> f64 {
    DEFAULT_OUTAGE_MARGIN
}

fn is_default_outage_margin(m: &f64) -> bool {
    *m == DEFAULT_OUTAGE_MARGIN
}

/// Mission keys that may be absent (no default value to show): the outage targets. A sweep may
/// vary them like any real-valued key.
pub(crate) const OPTIONAL_REAL_KEYS: [&str; 3] = [
    "planner.connection_outage_max",
    "planner.secrecy_outage_max",
    "planner.eh_outage_max",
];

impl OutageTargets {
    /// Whether any target is set.
    pub fn any(&self) -> bool {
        self.connection_outage_max.is_some()
            || self.secrecy_outage_max.is_some()
            || self.eh_outage_max.is_some()
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SimulationConfig {
    /// Monte Carlo runs (true eavesdropper positions).
    pub runs: usize,
    pub seed: u64,
    /// How the simulated source sets its rates: the plan's fixed codes (default) or the
    /// adaptive genie (docs/model.md, section 9).
    pub rates: RateModel,
}

/// One `--set section.key=VALUE` override (VALUE in TOML syntax).
#[derive(Debug, Clone, PartialEq)]
pub struct Override {
    pub key: String,
    pub value: toml::Value,
    /// The override as the user typed it, for messages.
    pub text: String,
}

impl Override {
    /// Parse `section.key=VALUE`. A VALUE that is not valid TOML is taken as a string when it
    /// is a bare word (so `--set channel.environment=suburban` works).
    pub fn parse(text: &str) -> Result<Self, InputError> {
        let origin = format!("--set {text}");
        let Some((key, value)) = text.split_once('=') else {
            return Err(InputError::new(
                origin,
                text,
                "(missing)",
                "an override has the form section.key=VALUE",
            ));
        };
        let key = key.trim();
        if key.is_empty() || key.split('.').any(|p| p.trim().is_empty()) {
            return Err(InputError::new(
                origin,
                key,
                value,
                "the key must be `name` or `section.key`",
            ));
        }
        let value_text = value.trim();
        let parsed = toml::from_str::<toml::Table>(&format!("v = {value_text}"))
            .ok()
            .and_then(|mut t| t.remove("v"));
        let value = match parsed {
            Some(v) => v,
            None if !value_text.is_empty()
                && value_text
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_') =>
            {
                toml::Value::String(value_text.to_string())
            }
            None => {
                return Err(InputError::new(
                    origin,
                    key,
                    value_text,
                    "VALUE must be in TOML syntax (a number, a string, an array like [0.8, 0.0], true/false)",
                ))
            }
        };
        Ok(Override {
            key: key.to_string(),
            value,
            text: text.to_string(),
        })
    }
}

impl Mission {
    /// The embedded paper mission (docs/model.md section 3).
    pub fn paper() -> Mission {
        Mission::from_toml_str(PAPER_MISSION_TOML, EMBEDDED_ORIGIN, &[])
            .expect("the embedded paper mission is valid")
    }

    /// Load a mission from a file (or the embedded default with `None`), apply the overrides,
    /// validate.
    pub fn load(path: Option<&Path>, overrides: &[Override]) -> Result<Mission, InputError> {
        match path {
            None => Mission::from_toml_str(PAPER_MISSION_TOML, EMBEDDED_ORIGIN, overrides),
            Some(path) => {
                let origin = path.display().to_string();
                let bytes = std::fs::read(path)
                    .map_err(|e| InputError::unreadable(path, "mission file", &e))?;
                let text = String::from_utf8(bytes).map_err(|e| {
                    InputError::new(
                        &origin,
                        "(file)",
                        format!("byte {}", e.utf8_error().valid_up_to()),
                        "a mission file must be UTF-8 text",
                    )
                })?;
                Mission::from_toml_str(&text, &origin, overrides)
            }
        }
    }

    /// Parse, override and validate a mission given as TOML text; `origin` names it in errors.
    pub fn from_toml_str(
        text: &str,
        origin: &str,
        overrides: &[Override],
    ) -> Result<Mission, InputError> {
        Mission::from_table(crate::input::parse_table(text, origin)?, origin, overrides)
    }

    /// Validate a mission given as a TOML table (also how a plan file's `mission` is re-read).
    pub fn from_table(
        table: toml::Table,
        origin: &str,
        overrides: &[Override],
    ) -> Result<Mission, InputError> {
        let mission = reader::read_mission(table, origin, overrides)?;
        feasibility::check(&mission, origin)?;
        Ok(mission)
    }

    /// The mission as a TOML table with every key (defaults filled in).
    pub fn to_table(&self) -> toml::Table {
        toml::Table::try_from(self).expect("a mission serializes to TOML")
    }

    /// The link model of this mission: the constants every rate and harvested power uses
    /// (docs/model.md, sections 2 and 4).
    /// How an error about a resolved mission names where it came from: `mission NAME`.
    pub fn origin(&self) -> String {
        format!("mission {:?}", self.name)
    }

    pub fn link_model(&self) -> LinkModel {
        LinkModel {
            altitude: self.geometry.altitude,
            path_loss_exponent: self.link.path_loss_exponent,
            beta_bar: self.beta_bar(),
            noise_mw: self.noise_mw(),
            harvester: self.link.harvester(),
            eh_threshold_mw: self.eh_threshold_mw(),
            destination: self.geometry.destination,
            eves: EveDiscs::new(&self.eve_discs()),
        }
    }

    /// The eavesdroppers' discs, from whichever form the mission gives them in: the
    /// `[[eavesdropper]]` array, or `geometry.eve_estimate` and `eve_radius`.
    pub fn eve_discs(&self) -> Vec<EveDisc> {
        if self.eavesdroppers.is_empty() {
            let (Some(estimate), Some(radius)) =
                (self.geometry.eve_estimate, self.geometry.eve_radius)
            else {
                unreachable!("a read mission has an eavesdropper")
            };
            vec![EveDisc { estimate, radius }]
        } else {
            self.eavesdroppers
                .iter()
                .map(|e| EveDisc {
                    estimate: e.estimate,
                    radius: e.radius,
                })
                .collect()
        }
    }

    /// The mission key of eavesdropper `k`'s disc radius, as messages name it.
    pub(crate) fn eve_radius_key(&self, k: usize) -> String {
        if self.eavesdroppers.is_empty() {
            "geometry.eve_radius".to_string()
        } else {
            format!("eavesdropper[{k}].radius")
        }
    }

    /// Slot length dt = T / N (s).
    pub(crate) fn slot_s(&self) -> f64 {
        self.time.duration_s / self.time.slots as f64
    }

    /// Largest move per slot d_tilde = V_max * dt.
    pub fn step(&self) -> f64 {
        self.geometry.max_speed * self.slot_s()
    }

    /// Noise power N0 (mW).
    pub fn noise_mw(&self) -> f64 {
        dbm_to_mw(self.link.noise_dbm)
    }

    /// Channel gain at unit distance beta_bar = gamma0 N0.
    pub fn beta_bar(&self) -> f64 {
        db_to_linear(self.link.gamma0_db) * self.noise_mw()
    }

    /// Energy-harvesting threshold Psi_H (mW).
    pub fn eh_threshold_mw(&self) -> f64 {
        dbm_to_mw(self.link.eh_threshold_dbm)
    }

    /// NLoS excess loss kappa (linear, <= 1).
    pub fn nlos_kappa(&self) -> f64 {
        db_to_linear(-self.channel.nlos_excess_db)
    }
}

pub(crate) fn dbm_to_mw(dbm: f64) -> f64 {
    10f64.powf(dbm / 10.0)
}

pub(crate) fn db_to_linear(db: f64) -> f64 {
    10f64.powf(db / 10.0)
}
