//! docs/results.md as `results_page` writes it, from two short figure sets: the provenance,
//! the note on the paper's figures, nine claim rows per method, the outages, and a gallery
//! whose every image exists.

use super::scratch;
use uavsim::figures::page::{results_page, Provenance};
use uavsim::figures::{make, Options, SweepOptions};
use uavsim::mission::Method;
use uavsim::mission::{Mission, Override};

#[test]
fn results_page_has_every_claim_row_and_figure() {
    let dir = scratch("page");
    let mission = Mission::load(None, &[Override::parse("time.slots=20").unwrap()]).unwrap();
    let mut sets = Vec::new();
    for method in [Method::Baseline, Method::Paper] {
        let opts = Options {
            out: dir.join("figures").join(method.name()),
            runs: 30,
            seed: 3,
            sweeps: Some(SweepOptions {
                runs: 10,
                points: Some(3),
            }),
            commit: Some("test-commit".into()),
        };
        sets.push(make(&mission, method, &opts).unwrap().measurements);
    }
    let provenance = Provenance {
        commit: "test-commit".into(),
        date: "2026-12-15".into(),
        seconds: 125,
        figures: "figures".into(),
    };
    let page = results_page(&sets, &provenance);
    assert_eq!(Provenance::parse(&page, "figures"), Some(provenance));
    assert!(page.contains("cannot be digitised"));
    // The default method is missing here: the paper method's tables and gallery come first.
    let paper = page.find("Algorithm 1 (`paper` method)").unwrap();
    let baseline = page.find("for the `baseline` method").unwrap();
    assert!(paper < baseline);
    for fig in 2..=10 {
        let row = format!("\n| {fig} | ");
        assert_eq!(
            page.matches(&row).count(),
            2,
            "Fig. {fig}: one row per method"
        );
    }
    assert!(page.contains("| `paper` | WoJ |"), "the outage table");
    let mut images = 0;
    for link in page.split("](").skip(1) {
        let target = link.split(')').next().unwrap();
        if target.ends_with(".png") {
            assert!(dir.join(target).is_file(), "{target}");
            images += 1;
        }
    }
    // Each method's figures, the baseline without a convergence plot.
    assert_eq!(images, sets[0].figures.len() + sets[1].figures.len());
    assert!(
        sets.iter().all(|m| m.figures.len() >= 15),
        "{images} images"
    );
}

/// The reliability section shows the sweep's own cells, row by row, and refuses a CSV that is
/// not the reliability sweep's.
#[test]
fn the_reliability_section_shows_the_sweep_cells() {
    use uavsim::figures::reliability::reliability_section;
    let csv = "point,planner.secrecy_outage_max,scheme,realised_asr_mean_bps_hz,\
realised_asr_ci95_low_bps_hz,realised_asr_ci95_high_bps_hz,predicted_delivered_asr_bps_hz,\
backoff_delivered_asr_bps_hz,connection_outage_probability,secrecy_outage_probability,\
eh_outage_probability\n\
0,0.05,FUJ,3.71189,3.70281,3.72097,3.70921,3.41362,0.04671,0.01953,0.33969\n\
0,0.05,WoJ,0,0,0,0,0,,,0.35904\n";
    let page = reliability_section(csv, "figures").unwrap();
    assert!(
        page.contains(
            "| 0.05 | FUJ | 3.7119 [3.7028, 3.7210] | 3.7092 | 3.4136 | 0.0467 | 0.0195 | 0.3397 |"
        ),
        "{page}"
    );
    // No transmitting slot: the outage shares are undefined, shown as '-'.
    assert!(
        page.contains(
            "| 0.05 | WoJ | 0.0000 [0.0000, 0.0000] | 0.0000 | 0.0000 | - | - | 0.3590 |"
        ),
        "{page}"
    );
    assert!(page.contains("figures/reliability/asr-vs-secrecy-outage-target.png"));
    assert!(reliability_section("point,scheme\n0,FUJ\n", "figures").is_err());
}
