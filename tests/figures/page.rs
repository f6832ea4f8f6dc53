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
