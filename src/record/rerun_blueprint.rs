//! The Rerun blueprint of a uavsim recording (`rerun` cargo feature): what the viewer opens
//! on. It is written by hand from Rerun's blueprint archetypes, rather than with the SDK's
//! `Blueprint` builder, so that it is deterministic (view and container ids are derived from
//! their roles, the blueprint store's id is the recording id) and can set view properties the
//! builder does not expose (the 3D camera, plot legends).
//!
//! Layout: a tab per view of the mission, the first active:
//! - **all schemes**: the 3D scene of every scheme's plan (routes, UAVs, trails, planned links),
//!   D, the disc and the featured run's true eavesdropper, beside one plot per quantity family
//!   ([`Family`]: secrecy rate, I_M and I_E, P_S and P_J, ζ, E_H, titled with the unit) holding
//!   every scheme's plan (thick) and featured run (thin, translucent), and a short key;
//! - one tab per scheme: its scene with labels and the featured run's links coloured by LoS
//!   state, the true eavesdroppers of every recorded run, and the family plots of that scheme
//!   with every recorded run (the other runs thinner and fainter, legend hidden).
//!
//! The 3D camera looks down on the zone from above and in front (Z up); the time panel is on
//! `mission_time`, paused at the start.

use super::rerun::{entity, KEY_ENTITY};
use super::series::Family;
use super::MissionRecord;
use crate::error::{Context, Result};
use crate::geom::Vec2;
use ::rerun::external::re_sdk_types::blueprint::archetypes::{
    ContainerBlueprint, EyeControls3D, PanelBlueprint, PlotLegend, TimePanelBlueprint,
    ViewBlueprint, ViewContents, ViewportBlueprint,
};
use ::rerun::external::re_sdk_types::blueprint::components::{
    ActiveTab, AutoLayout, AutoViews, ColumnShare, ContainerKind, Corner2D, Eye3DKind,
    IncludedContent, PanelState, PlayState, QueryExpression, RootContainer, RowShare, TimelineName,
    ViewClass,
};
use ::rerun::external::re_sdk_types::components::{Name, Position3D, Vector3D, Visible};
use ::rerun::external::re_sdk_types::datatypes::{Bool, Float32, Uuid};

/// Share of the width the 3D view takes beside the plots.
const SCENE_SHARE: f32 = 0.55;
/// Camera distance from the zone's centre, in zone radii, and its elevation angle (degrees).
const CAMERA_DISTANCE_ZONE_RADII: f64 = 2.6;
const CAMERA_ELEVATION_DEG: f64 = 62.0;

/// A container or view of the blueprint, by role.
enum Node {
    Container {
        role: String,
        kind: ContainerKind,
        name: String,
        children: Vec<Node>,
        shares: Vec<f32>,
    },
    View {
        role: String,
        class: &'static str,
        name: String,
        origin: String,
        contents: Vec<String>,
        /// 3D: (camera position, target).
        eye: Option<([f32; 3], [f32; 3])>,
        legend: bool,
    },
}

/// A fixed UUID for a blueprint role (FNV-1a of the role, as a version-8 UUID).
fn role_uuid(role: &str) -> [u8; 16] {
    let a = super::fnv1a64(role.as_bytes());
    let b = super::fnv1a64(format!("{role}#uavsim").as_bytes());
    let mut bytes = [0u8; 16];
    bytes[..8].copy_from_slice(&a.to_be_bytes());
    bytes[8..].copy_from_slice(&b.to_be_bytes());
    bytes[6] = (bytes[6] & 0x0f) | 0x80;
    bytes[8] = (bytes[8] & 0x3f) | 0x80;
    bytes
}

fn uuid_text(b: [u8; 16]) -> String {
    let h: String = b.iter().map(|x| format!("{x:02x}")).collect();
    format!(
        "{}-{}-{}-{}-{}",
        &h[..8],
        &h[8..12],
        &h[12..16],
        &h[16..20],
        &h[20..]
    )
}

impl Node {
    fn path(&self) -> String {
        match self {
            Node::Container { role, .. } => format!("container/{}", uuid_text(role_uuid(role))),
            Node::View { role, .. } => format!("view/{}", uuid_text(role_uuid(role))),
        }
    }

    fn log(&self, rec: &::rerun::RecordingStream) -> Result<()> {
        match self {
            Node::Container {
                kind,
                name,
                children,
                shares,
                ..
            } => {
                for c in children {
                    c.log(rec)?;
                }
                let mut arch = ContainerBlueprint::new(*kind)
                    .with_display_name(Name(name.clone().into()))
                    .with_contents(children.iter().map(|c| IncludedContent(c.path().into())));
                if !shares.is_empty() {
                    let s = shares.iter().map(|&v| Float32(v));
                    arch = match kind {
                        ContainerKind::Vertical => arch.with_row_shares(s.map(RowShare)),
                        _ => arch.with_col_shares(s.map(ColumnShare)),
                    };
                }
                if *kind == ContainerKind::Tabs {
                    if let Some(first) = children.first() {
                        arch = arch.with_active_tab(ActiveTab(first.path().as_str().into()));
                    }
                }
                rec.log(self.path(), &arch)?;
            }
            Node::View {
                class,
                name,
                origin,
                contents,
                eye,
                legend,
                ..
            } => {
                let path = self.path();
                let queries = contents.iter().map(|q| QueryExpression(q.clone().into()));
                rec.log(format!("{path}/ViewContents"), &ViewContents::new(queries))?;
                let arch = ViewBlueprint::new(ViewClass((*class).into()))
                    .with_display_name(Name(name.clone().into()))
                    .with_space_origin(origin.clone());
                rec.log(path.clone(), &arch)?;
                if let Some((position, target)) = eye {
                    let eye = EyeControls3D::new()
                        .with_kind(Eye3DKind::Orbital)
                        .with_position(Position3D::new(position[0], position[1], position[2]))
                        .with_look_target(Position3D::new(target[0], target[1], target[2]))
                        .with_eye_up(Vector3D::from([0.0, 0.0, 1.0]));
                    rec.log(format!("{path}/EyeControls3D"), &eye)?;
                }
                if *class == "TimeSeries" {
                    let legend = PlotLegend::new()
                        .with_corner(Corner2D::RightTop)
                        .with_visible(Visible(Bool(*legend)));
                    rec.log(format!("{path}/PlotLegend"), &legend)?;
                }
            }
        }
        Ok(())
    }
}

/// The camera: above and in front of the zone's centre (towards -y), looking at it.
fn camera(m: &MissionRecord) -> ([f32; 3], [f32; 3]) {
    let centre: Vec2 = m.link.destination;
    let widest_disc = m.link.eves.iter().map(|d| d.radius).fold(0.0, f64::max);
    let r = m.mission.geometry.zone_radius.max(widest_disc);
    let d = CAMERA_DISTANCE_ZONE_RADII * r;
    let el = CAMERA_ELEVATION_DEG.to_radians();
    let target = [
        centre.x as f32,
        centre.y as f32,
        (0.3 * m.link.altitude) as f32,
    ];
    let position = [
        centre.x as f32,
        (centre.y - d * el.cos()) as f32,
        (d * el.sin()) as f32,
    ];
    (position, target)
}

fn plot(role: String, name: String, contents: Vec<String>, legend: bool) -> Node {
    Node::View {
        role,
        class: "TimeSeries",
        name,
        origin: "/plots".into(),
        contents,
        eye: None,
        legend,
    }
}

fn scene(role: String, name: String, contents: Vec<String>, m: &MissionRecord) -> Node {
    Node::View {
        role,
        class: "3D",
        name,
        origin: "/world".into(),
        contents,
        eye: Some(camera(m)),
        legend: false,
    }
}

fn column(role: String, children: Vec<Node>) -> Node {
    let n = children.len() as f32;
    Node::Container {
        role,
        kind: ContainerKind::Vertical,
        name: String::new(),
        shares: vec![1.0 / n; children.len()],
        children,
    }
}

fn tab(role: String, name: String, scene: Node, plots: Node) -> Node {
    Node::Container {
        role,
        kind: ContainerKind::Horizontal,
        name,
        children: vec![scene, plots],
        shares: vec![SCENE_SHARE, 1.0 - SCENE_SHARE],
    }
}

/// The "all schemes" tab.
fn overview(m: &MissionRecord) -> Node {
    let mut contents = vec![
        "+ /world/**".to_string(),
        format!("- {}", entity::OTHER_EVES),
    ];
    for s in &m.schemes {
        let name = s.scheme().name();
        contents.push(format!("- /world/{name}/labels"));
        if let Some(k) = s.featured_run() {
            contents.push(format!("- /world/{name}/{}/**", entity::run(k)));
        }
        contents.push(format!("- /world/{name}/other_runs/**"));
    }
    let scene = scene(
        "scene/all".into(),
        "scene · all schemes".into(),
        contents,
        m,
    );
    let mut plots: Vec<Node> = Family::ALL
        .iter()
        .map(|f| {
            let mut contents = Vec::new();
            for s in &m.schemes {
                contents.push(format!("+ {}", entity::plot(*f, s.scheme(), "plan")));
                if let Some(k) = s.featured_run() {
                    contents.push(format!(
                        "+ {}",
                        entity::plot(*f, s.scheme(), &entity::run(k))
                    ));
                }
            }
            plot(
                format!("plot/all/{}", f.name()),
                f.title_with_unit(),
                contents,
                true,
            )
        })
        .collect();
    plots.push(Node::View {
        role: "key".into(),
        class: "TextDocument",
        name: "key".into(),
        origin: KEY_ENTITY.into(),
        contents: vec!["$origin".into()],
        eye: None,
        legend: false,
    });
    tab(
        "tab/all".into(),
        "all schemes".into(),
        scene,
        column("plots/all".into(), plots),
    )
}

/// The tab of one scheme.
fn scheme_tab(m: &MissionRecord, s: &super::SchemeHeader) -> Node {
    let name = s.scheme().name();
    let contents = vec![
        "+ /world".to_string(),
        "+ /world/destination/**".to_string(),
        "+ /world/eve_estimate/**".to_string(),
        "+ /world/zone".to_string(),
        "+ /world/true_eve/**".to_string(),
        format!("+ /world/{name}/**"),
        format!("- /world/{name}/other_runs/**"),
    ];
    let scene = scene(
        format!("scene/{name}"),
        format!("scene · {name}"),
        contents,
        m,
    );
    let plots = Family::ALL
        .iter()
        .map(|f| {
            plot(
                format!("plot/{name}/{}", f.name()),
                format!("{} · {name} ({})", f.title(), f.unit()),
                vec![format!("+ /plots/{}/{name}/**", f.name())],
                false,
            )
        })
        .collect();
    tab(
        format!("tab/{name}"),
        name.to_string(),
        scene,
        column(format!("plots/{name}"), plots),
    )
}

/// Log the blueprint of `m` to a blueprint stream and send it through `rec`, active and default.
pub(crate) fn send(rec: &::rerun::RecordingStream, m: &MissionRecord) -> Result<()> {
    let (bp, storage) = ::rerun::RecordingStreamBuilder::new(super::rerun::APPLICATION_ID)
        .recording_id(m.recording_id.clone())
        .blueprint()
        .memory()
        .context("starting the Rerun blueprint")?;
    bp.set_log_time_enabled(false);
    bp.set_log_tick_enabled(false);
    bp.set_time_sequence("blueprint", 0);
    let mut tabs = vec![overview(m)];
    tabs.extend(m.schemes.iter().map(|s| scheme_tab(m, s)));
    let root = Node::Container {
        role: "root".into(),
        kind: ContainerKind::Tabs,
        name: m.mission.name.clone(),
        children: tabs,
        shares: Vec::new(),
    };
    root.log(&bp)?;
    let root_id = Uuid {
        bytes: role_uuid("root"),
    };
    bp.log(
        "viewport",
        &ViewportBlueprint::new()
            .with_root_container(RootContainer(root_id))
            .with_auto_layout(AutoLayout(Bool(false)))
            .with_auto_views(AutoViews(Bool(false))),
    )?;
    bp.log(
        "time_panel",
        &TimePanelBlueprint::new()
            .with_state(PanelState::Expanded)
            .with_timeline(TimelineName(super::rerun::MISSION_TIME.into()))
            .with_play_state(PlayState::Paused),
    )?;
    bp.log(
        "selection_panel",
        &PanelBlueprint::new().with_state(PanelState::Collapsed),
    )?;
    let blueprint_id = bp
        .store_info()
        .map(|i| i.store_id)
        .context("the blueprint stream has a store id")?;
    let msgs = storage.take();
    rec.send_blueprint(
        msgs,
        ::rerun::external::re_log_types::BlueprintActivationCommand {
            blueprint_id,
            make_active: true,
            make_default: true,
        },
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn role_uuids_are_fixed_distinct_and_well_formed() {
        let a = uuid_text(role_uuid("tab/all"));
        assert_eq!(a, uuid_text(role_uuid("tab/all")));
        assert_ne!(a, uuid_text(role_uuid("tab/FUJ")));
        assert_eq!(a.len(), 36);
        assert_eq!(&a[14..15], "8", "version 8: {a}");
    }
}
