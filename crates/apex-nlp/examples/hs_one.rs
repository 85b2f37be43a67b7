//! Development aid: solve one Hock-Schittkowski problem verbosely.
//! `cargo run --release -p apex-nlp --example hs_one -- 71 [adaptive]`
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let number: u32 = args.get(1).and_then(|a| a.parse().ok()).unwrap_or(71);
    let mut s = apex_nlp::Settings::default();
    s.print_level = 3;
    if let Some(t) = std::env::var("TOL").ok().and_then(|v| v.parse().ok()) {
        s.tol = t;
    }
    if args.iter().any(|a| a == "adaptive") {
        s.mu_strategy = apex_nlp::MuStrategy::Adaptive;
    }
    let Some(p) = apex_testproblems::hs::problem(number) else {
        eprintln!("no HS{number:03}");
        return;
    };
    struct Show;
    impl apex_nlp::Observer for Show {
        fn on_iter(&mut self, _r: &apex_nlp::IterRecord, x: &[f64]) -> apex_nlp::Control {
            if x.len() <= 8 {
                println!("      x = {x:.6?}");
            }
            apex_nlp::Control::Continue
        }
    }
    let show = args.iter().any(|a| a == "x");
    let r = if show {
        apex_nlp::solve_with_observer(&p, &s, &mut Show)
    } else {
        apex_nlp::solve(&p, &s)
    };
    match r {
        Ok(sol) => println!("x = {:?}\nf* = {}", sol.x, p.optimal_objective),
        Err(e) => eprintln!("{e}"),
    }
}
