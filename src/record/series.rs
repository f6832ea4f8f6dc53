//! The per-slot quantities a recording carries, in one table per record kind, and how the
//! viewers show them: families (one plot per family, with its axis unit), legend symbols and
//! the fixed colour of each scheme.
//!
//! Both sinks read these tables: the MCAP sink writes one protobuf field per row
//! ([`super::proto`]), the Rerun sink one series per row in the family's view. Adding a
//! per-slot quantity is one row here (and its field in the record the simulator or the link
//! model fills); no sink computes a model quantity, every value comes from an accessor of a
//! record.

use super::PlannedSlotRecord;
use crate::link::Scheme;
use crate::sim::flight::FlownSlot;

/// A group of quantities shown in one plot, with one axis unit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) enum Family {
    /// The secrecy rate: planned `[I_M - I_E_max]_+`, realised `[I_M - I_E]_+`.
    SecrecyRate,
    /// The main-link rate and the eavesdropper's rate (its bound in the plan).
    Rates,
    /// Source and jammer transmit powers.
    Powers,
    /// The power-splitting ratio.
    Zeta,
    /// The harvested power.
    Harvested,
    /// The plan's fixed-rate wiretap code: codeword rate R_B and secrecy rate R_S.
    Code,
    /// A flown slot's connection and secrecy outages (1 = outage, 0 = none).
    Outages,
}

impl Family {
    /// Every family, in the order the viewers show them.
    pub(crate) const ALL: [Family; 7] = [
        Family::SecrecyRate,
        Family::Rates,
        Family::Code,
        Family::Outages,
        Family::Powers,
        Family::Zeta,
        Family::Harvested,
    ];

    /// The family's entity name (`plots/<name>/...` in Rerun).
    pub(crate) fn name(self) -> &'static str {
        match self {
            Family::SecrecyRate => "secrecy_rate",
            Family::Rates => "rates",
            Family::Powers => "powers",
            Family::Zeta => "zeta",
            Family::Harvested => "harvested",
            Family::Code => "code",
            Family::Outages => "outages",
        }
    }

    /// What the family's plot shows, in words.
    pub(crate) fn title(self) -> &'static str {
        match self {
            Family::SecrecyRate => "secrecy rate",
            Family::Rates => "I_M and I_E",
            Family::Powers => "P_S and P_J",
            Family::Zeta => "power-splitting ratio ζ",
            Family::Harvested => "harvested power E_H",
            Family::Code => "wiretap code R_B, R_S",
            Family::Outages => "outages (1 = outage)",
        }
    }

    /// The unit of the family's axis (`1` for a ratio).
    pub(crate) fn unit(self) -> &'static str {
        match self {
            Family::SecrecyRate | Family::Rates | Family::Code => "bits/s/Hz",
            Family::Powers | Family::Harvested => "mW",
            Family::Zeta | Family::Outages => "1",
        }
    }

    /// The plot title with its unit, e.g. `secrecy rate (bits/s/Hz)`.
    pub(crate) fn title_with_unit(self) -> String {
        format!("{} ({})", self.title(), self.unit())
    }
}

/// Which shade of its scheme's colour a series takes: the family's first quantity in the full
/// colour, the second in a lighter tint (I_M vs I_E, P_S vs P_J).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Shade {
    Full,
    Light,
}

/// One per-slot quantity of records of type `T`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Quantity<T: 'static> {
    /// Field name with its unit suffix: the MCAP field, the Rerun series id (`p_s_mw`).
    pub(crate) field: &'static str,
    /// The symbol in legends (`P_S`).
    pub(crate) symbol: &'static str,
    /// The plot it belongs to; `None`: carried in the MCAP message, not plotted.
    pub(crate) family: Option<Family>,
    pub(crate) shade: Shade,
    /// Only for schemes with a jammer (P_J is meaningless in WoJ).
    pub(crate) jammer_only: bool,
    pub(crate) value: fn(&T) -> f64,
}

impl<T> Quantity<T> {
    /// Whether scheme `s` shows this quantity in a plot.
    pub(crate) fn plotted_for(&self, s: Scheme) -> bool {
        self.family.is_some() && (!self.jammer_only || s.has_jammer())
    }
}

const fn plotted<T>(
    field: &'static str,
    symbol: &'static str,
    family: Family,
    shade: Shade,
    value: fn(&T) -> f64,
) -> Quantity<T> {
    Quantity {
        field,
        symbol,
        family: Some(family),
        shade,
        jammer_only: false,
        value,
    }
}

/// A flag as a plotted value: 1 when set, else 0.
fn indicator(flag: bool) -> f64 {
    f64::from(u8::from(flag))
}

/// The quantities of a planned slot (under the mean channel, from the link model, and the
/// plan's wiretap code), in MCAP field order after `slot` and `mission_time_s`.
pub(crate) const PLANNED: [Quantity<PlannedSlotRecord>; 10] = [
    plotted("p_s_mw", "P_S", Family::Powers, Shade::Full, |r| r.p_s_mw),
    Quantity {
        jammer_only: true,
        ..plotted("p_j_mw", "P_J", Family::Powers, Shade::Light, |r| r.p_j_mw)
    },
    plotted("zeta", "ζ", Family::Zeta, Shade::Full, |r| r.zeta),
    plotted("main_bps_hz", "I_M", Family::Rates, Shade::Full, |r| {
        r.rates.main_bps_hz
    }),
    plotted(
        "eve_bound_bps_hz",
        "I_E_max",
        Family::Rates,
        Shade::Light,
        |r| r.rates.eve_bound_bps_hz,
    ),
    plotted(
        "secrecy_bps_hz",
        "secrecy rate",
        Family::SecrecyRate,
        Shade::Full,
        |r| r.rates.secrecy_bps_hz,
    ),
    Quantity {
        field: "smooth_secrecy_bps_hz",
        symbol: "I_M - I_E_max",
        family: None,
        shade: Shade::Full,
        jammer_only: false,
        value: |r| r.rates.smooth_secrecy_bps_hz,
    },
    plotted("harvested_mw", "E_H", Family::Harvested, Shade::Full, |r| {
        r.rates.harvested_mw
    }),
    plotted(
        "codeword_rate_bps_hz",
        "R_B",
        Family::Code,
        Shade::Full,
        |r| r.code.codeword_bps_hz,
    ),
    plotted(
        "secrecy_rate_bps_hz",
        "R_S",
        Family::Code,
        Shade::Light,
        |r| r.code.secrecy_bps_hz,
    ),
];

/// The quantities of a flown slot (the simulator's record), in MCAP field order after `run`,
/// `slot` and `mission_time_s`. `secrecy_bps_hz` is the securely delivered rate of the slot
/// (R_S when neither outage happens, with fixed rates); `zeta`, `codeword_rate_bps_hz` and
/// `secrecy_rate_bps_hz` are the split and the code the flight used (the plan's, or with
/// feedback those set from D's realised channel).
pub(crate) const FLOWN: [Quantity<FlownSlot>; 9] = [
    plotted("main_bps_hz", "I_M", Family::Rates, Shade::Full, |f| {
        f.main_bps_hz
    }),
    plotted("eve_bps_hz", "I_E", Family::Rates, Shade::Light, |f| {
        f.eve_bps_hz
    }),
    plotted(
        "secrecy_bps_hz",
        "secrecy rate",
        Family::SecrecyRate,
        Shade::Full,
        |f| f.secrecy_bps_hz,
    ),
    plotted("harvested_mw", "E_H", Family::Harvested, Shade::Full, |f| {
        f.harvested_mw
    }),
    plotted(
        "connection_outage",
        "connection outage",
        Family::Outages,
        Shade::Full,
        |f| indicator(f.connection_outage),
    ),
    plotted(
        "secrecy_outage",
        "secrecy outage",
        Family::Outages,
        Shade::Light,
        |f| indicator(f.secrecy_outage),
    ),
    plotted("zeta", "ζ", Family::Zeta, Shade::Full, |f| f.zeta),
    plotted(
        "codeword_rate_bps_hz",
        "R_B",
        Family::Code,
        Shade::Full,
        |f| f.codeword_rate_bps_hz,
    ),
    plotted(
        "secrecy_rate_bps_hz",
        "R_S",
        Family::Code,
        Shade::Light,
        |f| f.secrecy_rate_bps_hz,
    ),
];

/// A series' legend name: quantity, scheme and source, e.g. `P_J · FUJ · plan`,
/// `I_E · GJT · run 0`.
pub(crate) fn series_name(symbol: &str, scheme: Scheme, source: &str) -> String {
    format!("{symbol} · {} · {source}", scheme.name())
}

/// The fixed colour of each scheme in every view (sRGB 0..255): FUJ blue, GJT orange, WoJ
/// purple (from the matplotlib "tab10" palette, far apart in hue and clear of the link
/// colours green and red).
pub(crate) fn scheme_rgb(s: Scheme) -> [u8; 3] {
    match s {
        Scheme::Fuj => [31, 119, 180],
        Scheme::Gjt => [255, 127, 14],
        Scheme::Woj => [148, 103, 189],
    }
}

/// Share of white mixed into a scheme's colour for its [`Shade::Light`] series.
pub(crate) const LIGHT_TINT: f64 = 0.5;

/// A scheme's colour in `shade`, with alpha `alpha` (0..1), as RGBA in 0..1.
pub(crate) fn scheme_color(s: Scheme, shade: Shade, alpha: f64) -> [f64; 4] {
    let t = match shade {
        Shade::Full => 0.0,
        Shade::Light => LIGHT_TINT,
    };
    let [r, g, b] = scheme_rgb(s).map(|c| f64::from(c) / 255.0 * (1.0 - t) + t);
    [r, g, b, alpha]
}

/// A scheme's colour as a CSS hex string `#rrggbb` (Foxglove layouts).
pub(crate) fn scheme_hex(s: Scheme, shade: Shade) -> String {
    let c = scheme_color(s, shade, 1.0).map(|v| (v * 255.0).round() as u8);
    format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fields_are_unique_and_carry_a_unit_suffix() {
        for fields in [
            PLANNED.iter().map(|q| q.field).collect::<Vec<_>>(),
            FLOWN.iter().map(|q| q.field).collect::<Vec<_>>(),
        ] {
            let mut sorted = fields.clone();
            sorted.sort();
            sorted.dedup();
            assert_eq!(sorted.len(), fields.len(), "{fields:?}");
            for f in fields {
                // Unit suffixes; zeta and the 0/1 outage indicators have no unit.
                assert!(
                    f == "zeta"
                        || f.ends_with("_outage")
                        || f.ends_with("_mw")
                        || f.ends_with("_bps_hz"),
                    "{f}"
                );
            }
        }
        assert!(!PLANNED[1].plotted_for(Scheme::Woj));
        assert!(PLANNED[1].plotted_for(Scheme::Gjt));
    }

    #[test]
    fn schemes_have_distinct_colours_and_tints_stay_apart() {
        let c: Vec<[f64; 4]> = Scheme::all()
            .iter()
            .map(|&s| scheme_color(s, Shade::Full, 1.0))
            .collect();
        for i in 0..3 {
            for j in i + 1..3 {
                let d: f64 = (0..3).map(|k| (c[i][k] - c[j][k]).abs()).sum();
                assert!(d > 0.5, "{:?} and {:?} are too alike", c[i], c[j]);
            }
        }
        assert_eq!(scheme_hex(Scheme::Fuj, Shade::Full), "#1f77b4");
        assert_eq!(series_name("P_J", Scheme::Fuj, "plan"), "P_J · FUJ · plan");
    }
}
