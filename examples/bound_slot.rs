use std::time::Instant;
use uavsim::bound::dual::SchemeProblem;
use uavsim::bound::inner::{InnerOptions, Prices};
use uavsim::mission::{Mission, Override};
use uavsim::Scheme;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let scheme = match args[1].as_str() {
        "fuj" => Scheme::Fuj,
        "gjt" => Scheme::Gjt,
        _ => Scheme::Woj,
    };
    let slot: usize = args[2].parse().unwrap();
    let ls: f64 = args[3].parse().unwrap();
    let lj: f64 = args[4].parse().unwrap();
    let tol: f64 = args[5].parse().unwrap();
    let cap: usize = args[6].parse().unwrap();
    let sets: Vec<Override> = args[7..]
        .iter()
        .map(|s| Override::parse(s).unwrap())
        .collect();
    let m = Mission::load(None, &sets).unwrap();
    let p = SchemeProblem::new(&m, scheme);
    let model = p.slot_model();
    let t = Instant::now();
    let opts = InnerOptions {
        absolute_tolerance: 1e-4,
        relative_tolerance: tol,
        max_cells: cap,
    };
    let s = model.solve(
        &p.groups[slot].0,
        Prices {
            source: ls,
            jammer: lj,
        },
        &opts,
        &[],
    );
    println!(
        "up {:.6} best {:?} cells {} conv {} archive {} secs {:.3}",
        s.upper_bps_hz,
        s.best.map(|b| (
            b.value(Prices {
                source: ls,
                jammer: lj
            }),
            b
        )),
        s.cells,
        s.converged,
        s.archive.len(),
        t.elapsed().as_secs_f64()
    );
}
