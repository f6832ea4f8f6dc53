//! Trajectory maps (paper Fig. 3), top views with equal scales:
//!
//! - `trajectories-<scheme>`: one scheme's routes in role colours (S black and solid, J orange
//!   and dashed, so they survive greyscale), direction arrows every [`ARROW_EVERY`] of the
//!   slots, start and end markers, hover stretches ringed with their length in slots, the
//!   baseline routes as a thin overlay; the sampled true eavesdroppers small and translucent
//!   under E's disc and `w_E_hat`; D and the flying zone.
//! - `trajectories`: every scheme's routes in one view, in the scheme colours (S solid, J
//!   dashed), for the paper's comparison of the three.
//!
//! A hover stretch is a run of at least [`HOVER_MIN_SLOTS`] slots whose moves are shorter
//! than [`HOVER_MOVE_FRACTION`] of the largest move per slot `V_max dt`.

use super::set::Context;
use crate::chart::style::{GREY, INK, LIGHT_GREY, ORANGE, PURPLE, SKY_BLUE};
use crate::chart::{hover_stretches, scheme_colour, Dash, MapChart, MapItem, Marker, Stroke};
use crate::geom::Vec2;
use crate::plan_file::SchemePlan;
use crate::sim::flight::{draw_eve_positions, run_rng};

/// Arrows per route (one every N / ARROW_EVERY slots).
pub(crate) const ARROW_EVERY: usize = 10;
/// A move shorter than this fraction of `V_max dt` counts as hovering.
pub(crate) const HOVER_MOVE_FRACTION: f64 = 0.1;
/// Shortest hover stretch marked (slots).
pub(crate) const HOVER_MIN_SLOTS: usize = 3;
/// Most sampled true eavesdroppers drawn on a map.
pub(crate) const MAX_DRAWN_EAVESDROPPERS: usize = 300;

const MAP_COLUMNS: [&str; 3] = ["x_lu", "y_lu", "radius_lu"];
const X_LABEL: &str = "x (length units)";
const Y_LABEL: &str = "y (length units)";

fn xy(v: &Vec2) -> (f64, f64) {
    (v.x, v.y)
}

fn route_points(route: &[Vec2]) -> Vec<(f64, f64)> {
    route.iter().map(xy).collect()
}

fn arrows_every(cx: &Context) -> usize {
    (cx.mission.time.slots / ARROW_EVERY).max(1)
}

/// A route with arrows, ends and hovers.
fn route(cx: &Context, label: String, stroke: Stroke, points: Vec<(f64, f64)>) -> MapItem {
    let hovers = hover_stretches(
        &points,
        HOVER_MOVE_FRACTION * cx.mission.step(),
        HOVER_MIN_SLOTS,
    );
    MapItem::Route {
        label,
        stroke,
        points,
        arrows_every: arrows_every(cx),
        ends: true,
        hovers,
    }
}

/// The ground items: the flying zone (first, under everything), then after the routes E's
/// disc, `w_E_hat` and D (on top).
fn zone(cx: &Context) -> MapItem {
    let g = &cx.mission.geometry;
    MapItem::Circle {
        label: format!("flying zone, radius {}", g.zone_radius),
        stroke: Stroke::line(LIGHT_GREY, 2),
        centre: xy(&g.destination),
        radius: g.zone_radius,
    }
}

fn ground_markers(cx: &Context) -> Vec<MapItem> {
    let g = &cx.mission.geometry;
    let discs = cx.mission.eve_discs();
    let mut items = Vec::new();
    for (k, disc) in discs.iter().enumerate() {
        let (name, hat) = if discs.len() == 1 {
            ("E".to_string(), "w_E_hat".to_string())
        } else {
            (format!("E{}", k + 1), format!("w_E{}_hat", k + 1))
        };
        items.push(MapItem::Circle {
            label: format!("{name}'s disc, R_E = {}", disc.radius),
            stroke: Stroke::line(PURPLE, 2).dashed(Dash::Dashed),
            centre: xy(&disc.estimate),
            radius: disc.radius,
        });
        items.push(MapItem::Point {
            label: format!("{hat} (estimated {name})"),
            marker: Marker::Cross,
            size: 8,
            colour: PURPLE,
            at: xy(&disc.estimate),
        });
    }
    items.extend([MapItem::Point {
        label: "D (destination)".into(),
        marker: Marker::Diamond,
        size: 7,
        colour: SKY_BLUE,
        at: xy(&g.destination),
    }]);
    items
}

/// One scheme's map.
pub(crate) fn scheme(cx: &Context, p: &SchemePlan) -> MapChart {
    let b = cx.baseline_of(p.scheme);
    let samples: Vec<(f64, f64)> = cx
        .mc
        .runs
        .iter()
        .find(|(s, _)| *s == p.scheme)
        .map(|(_, o)| {
            o.iter()
                .take(MAX_DRAWN_EAVESDROPPERS)
                .flat_map(|o| {
                    // Every eavesdropper of the run: the positions its stream drew first.
                    let eves = draw_eve_positions(&cx.link, &mut run_rng(cx.seed, o.run));
                    assert_eq!((eves[0].x, eves[0].y), (o.eve_x, o.eve_y), "run {}", o.run);
                    eves.iter().map(|e| (e.x, e.y)).collect::<Vec<_>>()
                })
                .collect()
        })
        .unwrap_or_default();
    let mut items = vec![
        zone(cx),
        MapItem::Scatter {
            label: format!("sampled true E ({})", samples.len()),
            marker: Marker::Circle,
            size: 2,
            colour: GREY,
            opacity: 0.35,
            points: samples,
        },
    ];
    // The baseline's routes: thin, dotted, faded, no arrows or marks.
    let overlay = |label: &str, colour, q: &[Vec2]| MapItem::Route {
        label: label.into(),
        stroke: Stroke::line(colour, 1).faded(0.55).dashed(Dash::Dotted),
        points: route_points(q),
        arrows_every: 0,
        ends: false,
        hovers: Vec::new(),
    };
    let mut notes = Vec::new();
    if cx.method != crate::mission::Method::Baseline {
        items.push(overlay("baseline S route", INK, b.design.q_s()));
        if p.scheme.has_jammer() {
            items.push(overlay("baseline J route", ORANGE, b.design.q_j()));
        }
        if same_route(p.design.q_s(), b.design.q_s()) && same_route(p.design.q_j(), b.design.q_j())
        {
            notes.push("The plan's routes are the baseline's (drawn over them).".to_string());
        }
    }
    if p.scheme.has_jammer() {
        let stroke = Stroke::line(ORANGE, 3).dashed(Dash::Dashed);
        items.push(route(
            cx,
            "J (jammer)".into(),
            stroke,
            route_points(p.design.q_j()),
        ));
    }
    items.push(route(
        cx,
        "S (source)".into(),
        Stroke::line(INK, 2),
        route_points(p.design.q_s()),
    ));
    items.extend(ground_markers(cx));
    MapChart {
        title: format!("{} trajectories {}", p.scheme, cx.tag()),
        x_label: X_LABEL.into(),
        y_label: Y_LABEL.into(),
        items,
        columns: MAP_COLUMNS.map(String::from),
        notes,
    }
}

fn same_route(a: &[Vec2], b: &[Vec2]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).norm() < 1e-9)
}

/// Notes naming the routes that are another scheme's ("GJT S = FUJ S, drawn over it").
fn same_routes(cx: &Context) -> Vec<String> {
    let mut notes = Vec::new();
    for (i, p) in cx.plans.iter().enumerate() {
        for q in &cx.plans[..i] {
            if same_route(p.design.q_s(), q.design.q_s()) {
                notes.push(format!("{} S = {} S (drawn over it).", p.scheme, q.scheme));
            }
            if p.scheme.has_jammer()
                && q.scheme.has_jammer()
                && same_route(p.design.q_j(), q.design.q_j())
            {
                notes.push(format!("{} J = {} J (drawn over it).", p.scheme, q.scheme));
            }
        }
    }
    notes
}

/// Every scheme's routes in one map.
pub(crate) fn all_schemes(cx: &Context) -> MapChart {
    let mut items = vec![zone(cx)];
    for p in &cx.plans {
        let colour = scheme_colour(p.scheme);
        if p.scheme.has_jammer() {
            let stroke = Stroke::line(colour, 2).dashed(Dash::Dashed);
            items.push(route(
                cx,
                format!("{} J", p.scheme),
                stroke,
                route_points(p.design.q_j()),
            ));
        }
        let stroke = Stroke::line(colour, 2);
        items.push(route(
            cx,
            format!("{} S", p.scheme),
            stroke,
            route_points(p.design.q_s()),
        ));
    }
    items.extend(ground_markers(cx));
    MapChart {
        title: format!("Trajectories of every scheme {}", cx.tag()),
        x_label: X_LABEL.into(),
        y_label: Y_LABEL.into(),
        items,
        columns: MAP_COLUMNS.map(String::from),
        notes: same_routes(cx),
    }
}
