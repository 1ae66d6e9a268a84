//! Load a model file and step it for a while under a constant excitation, printing a summary.
//!
//! `cargo run --release -p strand-sim --example run_model -- models/human-calibrated.json 1.0 0.0 [range|sparse]`
//!
//! The optional fourth argument chooses the KKT method (default: the model's,
//! `KktMethod::for_dofs`).
use std::sync::Arc;
use strand_sim::{observe, KktMethod, Model, Simulator};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let path = args
        .get(1)
        .map(String::as_str)
        .unwrap_or("models/human-calibrated.json");
    let duration: f64 = args.get(2).map(|s| s.parse()).transpose()?.unwrap_or(1.0);
    let level: f64 = args.get(3).map(|s| s.parse()).transpose()?.unwrap_or(0.0);
    let model = Arc::new(Model::from_file(path)?);
    let mut sim = Simulator::new(model.clone());
    match args.get(4).map(String::as_str) {
        None => {}
        Some("range") => sim.workspace_mut().set_kkt_method(&model, KktMethod::RangeSpace),
        Some("sparse") => sim.workspace_mut().set_kkt_method(&model, KktMethod::SparseLdl),
        Some(other) => return Err(format!("unknown KKT method `{other}`: give `range` or `sparse`").into()),
    }
    let u = vec![level; model.muscles.len()];
    let t0 = std::time::Instant::now();
    let mut k = 0;
    while sim.state().time < duration {
        sim.step(&u)?;
        k += 1;
        if k % 200 == 0 {
            let com = observe::center_of_mass(&model, sim.state());
            println!(
                "t = {:.3} s  com = ({:.4}, {:.4})",
                sim.state().time,
                com[0],
                com[1]
            );
        }
    }
    let el = t0.elapsed().as_secs_f64();
    let st = sim.workspace().stats();
    println!(
        "{k} steps in {el:.4} s = {:.2} us/step; fast {} fallback {} iters/step {:.2}",
        1e6 * el / k as f64,
        st.fast_path,
        st.fallbacks,
        st.active_set_iterations as f64 / st.fast_path.max(1) as f64
    );
    Ok(())
}
