//! The stored figures (docs/figures/<method>/) and docs/results.md are not older than the code
//! that made them: each method's plans, made again from the stored mission with the current
//! planner, have the stored plan digest; every listed figure is there with its CSV; and
//! docs/results.md is the page of the stored measurements. When this fails, run
//! `tools/make_results.sh` (a few minutes) and commit docs/.

use std::path::Path;
use uavsim::figures::measure::{plan_digest, Measurements, MEASUREMENTS_FILE};
use uavsim::figures::page::{Provenance, METHODS};
use uavsim::plan::plan_schemes;
use uavsim::Scheme;

fn docs() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/docs"))
}

fn stored() -> Vec<Measurements> {
    METHODS
        .iter()
        .map(|m| {
            let path = docs()
                .join("figures")
                .join(m.name())
                .join(MEASUREMENTS_FILE);
            Measurements::read(&path).unwrap_or_else(|e| panic!("{e:#}"))
        })
        .collect()
}

#[test]
fn stored_figures_are_not_older_than_the_planner() {
    for m in stored() {
        let dir = docs().join("figures").join(m.method.name());
        for stem in &m.figures {
            for ext in ["png", "csv"] {
                let f = dir.join(format!("{stem}.{ext}"));
                assert!(
                    f.is_file(),
                    "{} is missing: run tools/make_results.sh",
                    f.display()
                );
            }
        }
        let mission = m.mission().unwrap();
        let plans = plan_schemes(&mission, Scheme::all(), m.method).unwrap();
        assert_eq!(
            plan_digest(&mission, &plans),
            m.plan_digest,
            "docs/figures/{} was made by another planner than this one (its plans differ): run tools/make_results.sh",
            m.method
        );
    }
}

#[test]
fn results_page_is_the_page_of_the_stored_measurements() {
    let page = std::fs::read_to_string(docs().join("results.md")).unwrap();
    let provenance = Provenance::parse(&page, "figures").expect("docs/results.md names its commit");
    let sets = stored();
    for m in &sets {
        assert_eq!(
            m.commit.as_deref(),
            Some(provenance.commit.as_str()),
            "docs/figures/{} and docs/results.md come from different runs",
            m.method
        );
    }
    let want = uavsim::figures::reliability::page_with_reliability(
        &sets,
        &provenance,
        &docs().join("figures"),
    )
    .expect("the reliability section");
    assert!(
        want == page,
        "docs/results.md is not the page of docs/figures/*/measurements.json: run tools/make_results.sh"
    );
}
