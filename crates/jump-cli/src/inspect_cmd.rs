//! `jump inspect MODEL --pose NAME=VALUE,... [--json]`: each muscle's path length, moment arms
//! about every coordinate (named as `jump export` names them) and isometric force at full
//! activation, at a pose (jump-osim's inspection, by our engine's kinematics).

use crate::builtin;
use crate::Error;
use anyhow::Result;
use clap::Args;

/// `jump inspect`.
#[derive(Debug, Args)]
pub struct InspectArgs {
    /// Built-in model name or path to a JSON model file.
    pub model: String,
    /// Coordinate values, `NAME=VALUE,...` in rad (angles) and m (lengths), coordinates as
    /// `jump export` names them (a root's `<body>_tilt`, `<body>_tx`, `<body>_ty`, each
    /// hinge by its joint's name); the others keep the model's initial pose [default: the
    /// initial pose].
    #[arg(long, default_value = "", value_name = "NAME=VALUE,...")]
    pub pose: String,
    /// One JSON object per muscle and line: name, length_m, moment_arms_m (by coordinate
    /// name), isometric_force_n.
    #[arg(long)]
    pub json: bool,
}

/// Entry point of `jump inspect`.
pub fn run(args: InspectArgs) -> Result<()> {
    let loaded = builtin::load(&args.model)?;
    let model = &loaded.model;
    let bad = |e: jump_osim::Error| Error::Input(format!("{}: {e}", loaded.source));
    let tree = jump_osim::Tree::of(model).map_err(bad)?;
    let pose = jump_osim::parse_pose(&tree, &args.pose).map_err(bad)?;
    let report = jump_osim::inspect(model, &tree, &pose).map_err(bad)?;
    if args.json {
        for m in &report {
            let arms: serde_json::Map<String, serde_json::Value> = m
                .moment_arms_m
                .iter()
                .map(|(c, r)| (c.clone(), serde_json::json!(r)))
                .collect();
            let line = serde_json::json!({
                "name": m.name,
                "length_m": m.length_m,
                "moment_arms_m": arms,
                "isometric_force_n": m.isometric_force_n,
            });
            outln!("{line}")?;
        }
        return Ok(());
    }
    let pose_text: Vec<String> = tree
        .coordinates
        .iter()
        .zip(&pose)
        .map(|(c, v)| format!("{}={v:.4}", c.name))
        .collect();
    outln!("{} at {}", model.name(), pose_text.join(", "))?;
    outln!("(moment arms -dL/dq in mm: per rad for angles, per m x 1000 for lengths)")?;
    let hinges: Vec<(usize, &jump_osim::Coordinate)> = tree
        .coordinates
        .iter()
        .enumerate()
        .filter(|(_, c)| matches!(c.kind, jump_osim::CoordinateKind::Hinge(_)))
        .collect();
    let mut header = format!("{:<12} {:>10} {:>12}", "muscle", "length mm", "isometric N");
    for (_, c) in &hinges {
        header.push_str(&format!(" {:>12}", c.name));
    }
    outln!("{header}")?;
    for m in &report {
        let mut line = format!(
            "{:<12} {:>10.2} {:>12.1}",
            m.name,
            1000.0 * m.length_m,
            m.isometric_force_n
        );
        for (i, _) in &hinges {
            line.push_str(&format!(" {:>12.2}", 1000.0 * m.moment_arms_m[*i].1));
        }
        outln!("{line}")?;
    }
    outln!("(root coordinates' moment arms are zero: they move the whole model; --json lists them)")?;
    Ok(())
}
