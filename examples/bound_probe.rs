use std::time::Instant;
use uavsim::bound::dual::SchemeProblem;
use uavsim::bound::inner::InnerOptions;
use uavsim::bound::prices::{search, SearchOptions};
use uavsim::mission::{Mission, Override};
use uavsim::Scheme;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let scheme = match args[1].as_str() {
        "fuj" => Scheme::Fuj,
        "gjt" => Scheme::Gjt,
        _ => Scheme::Woj,
    };
    let ctol: f64 = args[2].parse().unwrap();
    let ftol: f64 = args[3].parse().unwrap();
    let ccap: usize = args[4].parse().unwrap();
    let fcap: usize = args[5].parse().unwrap();
    let sets: Vec<Override> = args[6..]
        .iter()
        .map(|s| Override::parse(s).unwrap())
        .collect();
    let m = Mission::load(None, &sets).unwrap();
    let p = SchemeProblem::new(&m, scheme);
    println!("groups {}", p.groups.len());
    let t = Instant::now();
    let opts = SearchOptions {
        coarse: InnerOptions {
            absolute_tolerance: 1e-3,
            relative_tolerance: ctol,
            max_cells: ccap,
        },
        fine: InnerOptions {
            absolute_tolerance: 1e-4,
            relative_tolerance: ftol,
            max_cells: fcap,
        },
        max_coarse: 8,
        price_tolerance: 1e-3,
    };
    let r = search(&p, &opts);
    let v = &r.best;
    let cells: usize = v.inner.iter().map(|s| s.cells).sum();
    let maxc = v.inner.iter().map(|s| s.cells).max().unwrap();
    let conv = v.inner.iter().filter(|s| s.converged).count();
    for (k, s) in v.inner.iter().enumerate() {
        if std::env::var("SLOTS").is_ok() && (!s.converged || s.cells > 300000) {
            println!(
                "slot {k} cells {} up {} best {:?}",
                s.cells,
                s.upper_bps_hz,
                s.best.map(|b| b.value(v.prices))
            );
        }
    }
    println!("evals {} prices {:?} upper {:.6} estimate {:.6} sub {:?} cells {} max {} converged {}/{} secs {:.2}", r.evaluations, v.prices, v.upper_bps_hz, v.estimate_bps_hz, v.subgradient, cells, maxc, conv, v.inner.len(), t.elapsed().as_secs_f64());
}
