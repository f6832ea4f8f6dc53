//! The per-slot secrecy outage of `montecarlo::slot_secrecy_outage` against the summary, under
//! the fixed-rate codes and the adaptive rates alike.

use uavsim::channel::{Channel, ChannelMode};
use uavsim::link::RateModel;
use uavsim::mission::Method;
use uavsim::mission::{Mission, Override};
use uavsim::plan::plan_scheme;
use uavsim::sim::flight::Flight;
use uavsim::sim::montecarlo::{self, slot_secrecy_outage};
use uavsim::Scheme;

#[test]
fn slot_outage_averages_to_the_summary_outage() {
    let m = Mission::load(None, &[Override::parse("time.slots=20").unwrap()]).unwrap();
    let (runs, seed) = (300, 7);
    let mut some_outage = false;
    for (&scheme, rates) in Scheme::all()
        .iter()
        .flat_map(|s| [(s, RateModel::Fixed), (s, RateModel::Adaptive)])
    {
        let plan = plan_scheme(&m, scheme, Method::Baseline).unwrap();
        let flight = Flight::of_plan(&m, &plan, rates, Channel::new(&m, ChannelMode::Stochastic));
        let per_slot = slot_secrecy_outage(&flight, runs, seed);
        assert_eq!(per_slot.len(), 20);
        for (n, p) in per_slot.iter().enumerate() {
            assert_eq!(p.is_some(), flight.transmitting(n), "slot {n}");
            assert!(p.is_none_or(|p| (0.0..=1.0).contains(&p)));
        }
        let mc = montecarlo::simulate(
            &m,
            std::slice::from_ref(&plan),
            montecarlo::MonteCarloOptions {
                runs,
                seed,
                mode: ChannelMode::Stochastic,
                rates,
            },
            false,
        );
        let summary = mc.summary.schemes[0].secrecy_outage_probability;
        let tx: Vec<f64> = per_slot.iter().flatten().copied().collect();
        match summary {
            None => assert!(tx.is_empty()),
            Some(s) => {
                // Every run has the same transmitting slots, so the mean over runs of the
                // per-run outage equals the mean over transmitting slots of the per-slot one.
                let mean = tx.iter().sum::<f64>() / tx.len() as f64;
                assert!(
                    (mean - s).abs() < 1e-12,
                    "{scheme} {rates:?}: {mean} vs {s}"
                );
                some_outage |= s > 0.0;
            }
        }
        // Same bytes on another call (deterministic whatever the thread schedule).
        assert_eq!(per_slot, slot_secrecy_outage(&flight, runs, seed));
    }
    assert!(
        some_outage,
        "the test mission should show some secrecy outage"
    );
}
